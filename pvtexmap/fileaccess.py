"""What a model file may open, the error a bad file raises, and writes that leave no half file.

Every file a user opens may come from someone else, so a model is believed
only after it is checked:

- :class:`ModelFolder` resolves the files a model names (glTF buffers and
  images, OBJ material libraries, MTL images). A reference is opened only
  when its resolved path (percent-decoded for URIs, symlinks followed) is a
  regular file inside the model's folder or one of the caller's search
  paths. Anything else (an absolute path, ``..`` out of the folder, a drive
  letter, a UNC path, ``file://`` or any other URL scheme) is looked up by
  its file name in those folders, as Blender's importers do for paths from
  the artist's machine, and otherwise not opened at all.
- :class:`FileFormatError` (a ``ValueError``) names the file, the element at
  fault (``accessor 3``, ``node 7``, ``line 1204``) and what is wrong.
- :func:`replacing` writes a file under a temporary name and renames it over
  the target only once it is complete.

Only the standard library (and the advice texts of :mod:`pvtexmap.names`) is imported here.
"""

from __future__ import annotations

import contextlib
import os
import re
import stat
import tempfile
import urllib.parse
import warnings
from pathlib import Path, PurePosixPath, PureWindowsPath

from .names import advised

#: The largest file a model may name (buffers, images, material libraries), in bytes.
MAX_FILE_BYTES = 1 << 32
#: The largest image file a model may name, in bytes: a 2**28-pixel 16-bit RGBA PNG
#: stored without compression is 2 GiB, a real texture file far less.
MAX_IMAGE_BYTES = 1 << 31
#: The most pixels (width x height) an image file may declare before it is refused:
#: far above any real texture (16384 x 16384 is 2**28), far below what exhausts memory.
MAX_PIXELS = 2**28


class FileFormatError(ValueError):
    """A file that cannot be read as what it claims to be.

    Parameters
    ----------
    path : str or os.PathLike
        The file at fault.
    problem : str
        What is wrong, and where the format says what is right.
    element : str, optional
        The part of the file at fault: ``"accessor 3"``, ``"node 7"``,
        ``"line 1204"``.
    advice : str, optional
        What to do, a key of :data:`pvtexmap.names.ADVICE` (each front end says it
        in its own terms: :meth:`said`).

    Examples
    --------
    >>> from pvtexmap import FileFormatError
    >>> error = FileFormatError("model.gltf", "its count 5 is past the buffer view",
    ...                         element="accessor 3")
    >>> str(error)
    "cannot read 'model.gltf': accessor 3: its count 5 is past the buffer view"
    >>> isinstance(error, ValueError), error.element
    (True, 'accessor 3')
    """

    def __init__(self, path, problem, *, element=None, advice=None):
        self.path, self.problem, self.element, self.advice = str(path), problem, element, advice
        super().__init__(self.said())

    @property
    def text(self):
        """The message without the advice."""
        return f"cannot read {self.path!r}: {self.element + ': ' if self.element else ''}" \
               f"{self.problem}"

    def said(self, spell=str, front_end="python"):
        """The message with the advice as ``front_end`` says it (``spell``, the option
        names of other errors, is not needed: a file's fault names no option)."""
        return advised(self.text, self.advice, front_end)

    def __reduce__(self):  # pickled with its parts (multiprocessing, MPI)
        return _file_format_error, (self.path, self.problem, self.element, self.advice)


def _file_format_error(path, problem, element, advice):
    return FileFormatError(path, problem, element=element, advice=advice)


def fault(error):
    """``(text, advice)`` of an error: its message without the advice and the advice's key
    (of :data:`pvtexmap.names.ADVICE`), or its message and None for an error without."""
    return getattr(error, "text", str(error)), getattr(error, "advice", None)


class AdvisedWarning(UserWarning):
    """A warning about a file that ends with advice (a key of
    :data:`pvtexmap.names.ADVICE`, or None): ``str()`` says it as the Python API does,
    :meth:`said` as another front end does."""

    def __init__(self, text, advice=None):
        self.text, self.advice = text, advice
        super().__init__(self.said())

    def said(self, spell=str, front_end="python"):
        return advised(self.text, self.advice, front_end)


class OutsideReferenceWarning(AdvisedWarning):
    """A model names a file that is not inside its folder (or a search path): not opened."""

    def __init__(self, text):
        super().__init__(text, "outside")


_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]+:")  # two letters or more: C: is a drive


class ModelFolder:
    """The folders a model's references may resolve into, and the checked reads from them.

    Parameters
    ----------
    model : str or os.PathLike
        The model file; its folder is the first root.
    search_paths : sequence of str or os.PathLike, optional
        More folders whose files the model may name (a shared texture
        library, say).
    allow_outside : bool, default: False
        Trust the model: open what it names wherever it is (URL schemes
        other than plain paths are still refused; nothing is ever fetched
        from a network).

    Examples
    --------
    >>> import os, tempfile
    >>> from pvtexmap.fileaccess import ModelFolder
    >>> folder = tempfile.mkdtemp()
    >>> with open(os.path.join(folder, "tex.png"), "wb") as f:
    ...     _ = f.write(b"...")
    >>> model = ModelFolder(os.path.join(folder, "model.obj"))
    >>> model.resolve("tex.png").name
    'tex.png'
    >>> model.resolve(r"C:\\Users\\artist\\tex.png").name  # the artist's path, by its name
    'tex.png'
    >>> model.resolve("../../etc/passwd", warn=False) is None
    True
    """

    def __init__(self, model, *, search_paths=(), allow_outside=False):
        if isinstance(search_paths, (str, os.PathLike)):
            search_paths = [search_paths]
        self.model = Path(model)
        self.roots = [self.model.parent.resolve()]
        for folder in search_paths:
            folder = Path(folder).resolve()
            if not folder.is_dir():
                raise ValueError(f"search path {str(folder)!r} is not a folder")
            self.roots.append(folder)
        self.allow_outside = bool(allow_outside)

    def contains(self, path):
        """Whether the resolved ``path`` lies inside the roots (always, with allow_outside)."""
        return self.allow_outside or any(path.is_relative_to(root) for root in self.roots)

    def resolve(self, reference, *, uri=False, what="file", warn=True):
        """The regular file inside the roots that ``reference`` names, or None.

        Parameters
        ----------
        reference : str
            As the model writes it: a relative path, an absolute one from the
            artist's machine, or (``uri=True``) a percent-encoded URI.
        uri : bool, default: False
            Percent-decode ``reference`` first (glTF's URIs); a ``file:``
            URI is refused like any other scheme.
        what : str, optional
            What to call the reference in the warning.
        warn : bool, default: True
            Warn when nothing is opened: a ``UserWarning`` for a relative
            path that names nothing inside the roots (a file left out of the
            model), an :class:`OutsideReferenceWarning` for anything else (a
            path out of the roots, a URL, a link out, a folder, a device).

        Returns
        -------
        pathlib.Path or None
            The resolved path (symlinks followed) of a regular file inside
            the roots, or None when there is none.
        """
        text = urllib.parse.unquote(reference) if uri else reference
        plain = "\0" not in text and not _SCHEME.match(text)
        found = self._find(text) if plain else None
        if found is None and warn:
            roots = " or ".join(repr(str(r)) for r in self.roots)
            if plain and self._missing(text):
                warnings.warn(f"{str(self.model)!r}: its {what} {reference!r} does not exist in "
                              f"{roots}; it is left out", UserWarning, stacklevel=3)
            else:
                warnings.warn(OutsideReferenceWarning(
                    f"{str(self.model)!r}: its {what} {reference!r} is not a file inside "
                    f"{roots}; it is not opened"), stacklevel=3)
        return found

    def _missing(self, text):
        """Whether the relative path ``text`` stays inside every root and names nothing
        there (not even a link or a folder): a file left out of the model, not one outside."""
        if PureWindowsPath(text).drive or text.startswith(("/", "\\")):
            return False
        relative = text.replace("\\", "/")
        for root in self.roots:
            candidate = os.path.normpath(os.path.join(root, relative))
            if not candidate.startswith(os.path.join(str(root), "")) or os.path.lexists(candidate):
                return False
        return True

    def _find(self, text):
        windows = PureWindowsPath(text)
        named_elsewhere = bool(windows.drive) or text.startswith(("/", "\\"))
        relative = PurePosixPath(text.replace("\\", "/"))
        if not named_elsewhere:
            for root in self.roots:
                found = self._regular(root / relative)
                if found is not None:
                    return found
        elif self.allow_outside and not windows.drive:
            found = self._regular(Path(text))
            if found is not None:
                return found
        name = windows.name  # the file name, whichever separator the artist's system used
        if name in ("", ".", ".."):
            return None
        for root in self.roots:
            found = self._regular(root / name)
            if found is not None:
                return found
        return None

    def _regular(self, path):
        try:
            resolved = path.resolve(strict=True)
            mode = resolved.stat().st_mode
        except (OSError, RuntimeError, ValueError):  # missing, a symlink loop, a bad name
            return None
        if not stat.S_ISREG(mode) or not self.contains(resolved):
            return None
        return resolved

    def read_bytes(self, path, *, limit=MAX_FILE_BYTES, length=None, element=None):
        """The bytes of a file :meth:`resolve` gave (see :func:`read_bytes`), a refusal
        naming the model."""
        return read_bytes(path, limit=limit, length=length, model=self.model, element=element)


def read_bytes(path, *, limit=MAX_FILE_BYTES, length=None, model=None, element=None):
    """The bytes of the file ``path``, refused past ``limit`` bytes.

    ``length`` reads no more than the first ``length`` bytes (a glTF buffer's
    ``byteLength``), however long the file is; ``limit`` then applies to those.

    Raises
    ------
    FileFormatError
        Naming ``model`` (default: ``path`` itself) and ``element``: the file is
        larger than ``limit``, more than the process can hold, or cannot be read.
    """
    model = path if model is None else model
    try:
        with open(path, "rb") as file:
            size = os.fstat(file.fileno()).st_size
            if length is not None:
                size = min(size, length)
            if size > limit:
                raise FileFormatError(model, f"{str(path)!r} is {size} bytes, more than the "
                                      f"{limit} this reader takes", element=element)
            return file.read(size)  # no more: a buffer of ``limit`` would be allocated
    except MemoryError:
        raise FileFormatError(model, f"{str(path)!r} is {size} bytes, more than this process "
                              "can hold", element=element) from None
    except OSError as error:
        raise FileFormatError(model, f"cannot open {str(path)!r}: {error.strerror or error}",
                              element=element) from None


@contextlib.contextmanager
def replacing(path):
    """Open ``path`` for writing (binary) under a temporary name beside it; rename it over
    ``path`` only when the block ends without an error, so a failed write leaves no half
    file and an existing one as it was.

    Examples
    --------
    >>> import os, tempfile
    >>> from pvtexmap.fileaccess import replacing
    >>> path = os.path.join(tempfile.mkdtemp(), "out.txt")
    >>> with replacing(path) as file:
    ...     _ = file.write(b"whole")
    >>> open(path, "rb").read()
    b'whole'
    """
    path = Path(path)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part",
                                             dir=path.parent)
    try:
        with os.fdopen(descriptor, "wb") as file:
            yield file
        os.chmod(temporary, 0o666 & ~_UMASK)
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def _umask():
    """The process's umask, read once at import (setting and restoring it later would race
    other threads' new files)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _umask()
