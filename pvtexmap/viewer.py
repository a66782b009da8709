"""A textured mesh in a web browser: one self-contained HTML page drawn with three.js.

The page holds the mesh as a GLB written by :func:`pvtexmap.save` (base64 in the
page) and three.js with its GLTFLoader, OrbitControls and the meshopt and Draco
decoders (bundled with the package in ``pvtexmap/web``, their licences beside
them), so it opens offline and fetches nothing. Only numpy and vtkmodules are imported here (through
:mod:`pvtexmap.textured`); IPython and anywidget only inside a notebook.
"""

from __future__ import annotations

import base64
import functools
import html
import http.server
import json
import os
import string
import struct
import tempfile
import threading
import webbrowser
from importlib import resources
from pathlib import Path

__all__ = ["page", "view"]

# the height of the view inside a notebook, in CSS pixels
NOTEBOOK_HEIGHT = 600


@functools.cache
def _asset(name):
    """The text of a file of ``pvtexmap/web``."""
    return resources.files("pvtexmap").joinpath("web", name).read_text(encoding="utf-8")


def _decoders(glb):
    """The decoders the page needs for the GLB bytes ``glb`` (pvtexmap's own), as the
    viewer's ``options.decoders``: Draco's for ``KHR_draco_mesh_compression``, Basis
    Universal's transcoder for ``KHR_texture_basisu`` (meshopt's is in the bundle, a few
    kilobytes)."""
    length, = struct.unpack_from("<I", glb, 12)
    used = json.loads(glb[20:20 + length]).get("extensionsUsed", ())
    decoders = {}
    for extension, name, js, wasm in (
            ("KHR_draco_mesh_compression", "draco", "draco_wasm_wrapper.js",
             "draco_decoder.wasm"),
            ("KHR_texture_basisu", "ktx2", "basis_transcoder.js", "basis_transcoder.wasm")):
        if extension in used:
            data = resources.files("pvtexmap").joinpath("web", wasm).read_bytes()
            decoders[name] = {"js": _asset(js), "wasm": base64.b64encode(data).decode("ascii")}
    return decoders


def _glb(mesh_or_file, options):
    """The bytes of the GLB :func:`pvtexmap.save` writes of a mesh, of what
    :func:`pvtexmap.read` returns, or of a textured file read first."""
    from . import ops, textured

    if isinstance(mesh_or_file, (str, os.PathLike)):
        if options:
            raise TypeError(f"{', '.join(sorted(options))}: a file brings its own materials; "
                            "read it with pvtexmap.read and pass the mesh with its images "
                            "instead")
        mesh_or_file = textured.read(mesh_or_file)
    if isinstance(mesh_or_file, tuple):
        if options:
            raise TypeError(f"{', '.join(sorted(options))}: (mesh, materials) brings its own "
                            "materials; pass the mesh alone with its images instead")
        mesh, materials = textured.as_textured_mesh(mesh_or_file)
        options = {"materials": materials}
    else:
        mesh = mesh_or_file
    with tempfile.TemporaryDirectory(prefix="pvtexmap-view-") as folder:
        path = Path(folder, "mesh.glb")
        ops.save(mesh, path, **options)
        return path.read_bytes()


def page(mesh_or_file, *, title=None, **options):
    """The viewer page of a mesh: one HTML document that needs nothing else.

    Parameters
    ----------
    mesh_or_file : pyvista.PolyData, vtkPolyData, (mesh, materials) or path
        A surface mesh (with ``options`` giving its images), what
        :func:`pvtexmap.read` returns, or a textured file (``.glb``,
        ``.gltf``, ``.obj``, ``.ply``) read with :func:`pvtexmap.read`.
    title : str, optional
        The page's title (default: the file's name, or ``"pvtexmap"``).
    **options
        For a mesh: what ``mesh.texmap.save`` takes (``texture``,
        ``normal_map``, ``occlusion``, ``metallic_roughness``, ``emissive``,
        ``materials``, ``scalars``, ``cmap``, ``clim``, ``tcoords``, and
        ``compress`` for a smaller page of a large mesh: the page holds the
        decoder it needs).

    Returns
    -------
    str
        The HTML.

    Examples
    --------
    >>> import pyvista as pv
    >>> from pvtexmap.textures import checker
    >>> from pvtexmap.viewer import page
    >>> html = page(pv.Sphere().texmap.spherical(up="z"), texture=checker(64, 32))
    >>> html.startswith("<!DOCTYPE html>"), "https://" in html
    (True, False)
    """
    if title is None:
        title = (Path(mesh_or_file).name if isinstance(mesh_or_file, (str, os.PathLike))
                 else "pvtexmap")
    return _document(_glb(mesh_or_file, options), title)


def _document(glb, title):
    """The page of the GLB bytes ``glb``."""
    decoders = _decoders(glb)
    # Basis Universal's transcoder (emscripten's embind) builds its functions from strings
    evaluates = " 'unsafe-eval'" if "ktx2" in decoders else ""
    # "</" would end the script element the decoders are written into
    decoders = json.dumps(decoders).replace("</", "<\\/")
    glb = base64.b64encode(glb).decode("ascii")
    # 76-character lines, as MIME writes base64: atob ignores the breaks
    glb = "\n".join(glb[i:i + 76] for i in range(0, len(glb), 76))
    return string.Template(_asset("viewer.html")).substitute(
        title=html.escape(str(title)), three=_asset("three-bundle.min.js"),
        viewer=_asset("viewer.js"), glb=glb, decoders=decoders, evaluates=evaluates)


class _Handler(http.server.SimpleHTTPRequestHandler):
    """Serves the page's folder, without a line per request on stderr."""

    def log_message(self, format, *args):
        pass


def _serve(path, *, port=0):
    """An HTTP server on localhost (a free port unless ``port`` is given) serving the
    folder of ``path`` from a daemon thread, and the page's URL."""
    handler = functools.partial(_Handler, directory=str(Path(path).parent))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", port), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}/{Path(path).name}"


def _in_notebook():
    """Whether this runs in a Jupyter kernel."""
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


@functools.cache
def _widget_class():
    """The anywidget class of the view (anywidget imported here, only when used)."""
    import anywidget
    import traitlets

    render = """
export default { render({ model, el }) {
  el.style.height = model.get('height') + 'px';
  const text = atob(model.get('glb'));
  const glb = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) glb[i] = text.charCodeAt(i);
  el.pvtexmapViewer = pvtexmapView(el, glb, { decoders: model.get('decoders') });
} };
"""

    class Viewer(anywidget.AnyWidget):
        """A textured mesh drawn with three.js in a notebook cell."""

        _esm = _asset("three-bundle.min.js") + "\n" + _asset("viewer.js") + render
        glb = traitlets.Unicode().tag(sync=True)
        decoders = traitlets.Dict().tag(sync=True)
        height = traitlets.Int(NOTEBOOK_HEIGHT).tag(sync=True)

    return Viewer


def _notebook(mesh_or_file, title, options):
    """The view in a notebook cell: an anywidget if it is installed, else the page in an
    iframe (its ``srcdoc``)."""
    try:
        viewer = _widget_class()
    except ImportError:
        from IPython.display import HTML

        document = html.escape(page(mesh_or_file, title=title, **options), quote=True)
        return HTML(f'<div><iframe srcdoc="{document}" style="width: 100%; height: '
                    f'{NOTEBOOK_HEIGHT}px; border: 0"></iframe></div>')
    glb = _glb(mesh_or_file, options)
    return viewer(glb=base64.b64encode(glb).decode("ascii"), decoders=_decoders(glb))


def view(mesh_or_file, path=None, *, serve=False, open_browser=None, title=None, **options):
    """Show a textured mesh in a web browser or a notebook, with every map it has.

    The page draws the mesh with three.js: base colour, normal map (with the
    file's tangents), occlusion, emissive and metallic-roughness; orbit
    controls (drag to turn, wheel to zoom, right-drag to pan), a light that
    follows the camera, and toggles for a UV checker, the normal map and the
    tangent frames (T red, B green, N blue). It is one HTML file: the mesh is
    a GLB in it and three.js is bundled with pvtexmap, so it opens offline.

    Parameters
    ----------
    mesh_or_file : pyvista.PolyData, vtkPolyData, (mesh, materials) or path
        What :func:`pvtexmap.viewer.page` takes.
    path : str or os.PathLike, optional
        Write the page here. Without it: in a Jupyter notebook the view is
        returned as a widget (through anywidget when installed, the
        ``pvtexmap[web]`` extra; else the page in an iframe); elsewhere the
        page goes to a temporary file, opened in the web browser.
    serve : bool, default: False
        Also serve the page on localhost (a free port), print its URL and
        wait until interrupted (Ctrl-C).
    open_browser : bool, optional
        Open the page (or its URL) in the default web browser; default: when
        ``path`` is not given.
    title : str, optional
        The page's title.
    **options
        For a mesh, its images: what ``mesh.texmap.save`` takes.

    Returns
    -------
    pathlib.Path or widget
        The page written, or the notebook's widget.

    Examples
    --------
    >>> import pyvista as pv
    >>> import pvtexmap
    >>> from pvtexmap.textures import bumps_normal_map, checker
    >>> globe = pv.Sphere().texmap.spherical(up="z")
    >>> pvtexmap.view(globe, "globe.html", texture=checker(256, 128),
    ...               normal_map=bumps_normal_map(256, 128))  # doctest: +SKIP
    PosixPath('globe.html')
    """
    if path is None and not serve and _in_notebook():
        return _notebook(mesh_or_file, title, options)
    document = page(mesh_or_file, title=title, **options)
    if open_browser is None:
        open_browser = path is None
    if path is None:
        path = Path(tempfile.mkdtemp(prefix="pvtexmap-view-"), "view.html")
    path = Path(path)
    if path.suffix.lower() not in (".html", ".htm"):
        raise ValueError(f"the page {str(path)!r} needs the suffix .html")
    if not path.parent.is_dir():
        raise ValueError(f"folder {str(path.parent)!r} does not exist; create it first")
    partial = path.with_name(f".{path.name}.partial")
    partial.write_text(document, encoding="utf-8")
    partial.replace(path)
    if not serve:
        if open_browser:
            webbrowser.open(path.resolve().as_uri())
        return path
    server, url = _serve(path)
    try:  # a Ctrl-C from the moment the server runs stops it
        print(f"serving {url} (Ctrl-C to stop)", flush=True)
        if open_browser:
            webbrowser.open(url)
        threading.Event().wait()
    except KeyboardInterrupt:
        pass
    finally:
        server.shutdown()
        server.server_close()
    return path
