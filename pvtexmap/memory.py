"""Memory for the large arrays pvtexmap makes, reused from one call to the next.

A split mesh needs all of its point arrays anew (the points, every point-data
array, ``vtkOriginalPointIds``) and often its connectivity: about 220 MB for a
2-million-point sphere whose tangent frames split along a mirror line. Memory
the process frees goes back to the system, and the next call faults every
page of its new arrays in again; on a virtual machine that hands freed memory
back to its host this costs more than the work (the 2-million-point mirrored
``tangents()`` of ``benchmarks/bench_tangents.py`` took 93-144 ms so, and
80-101 ms with the cache below).

So the large arrays (4 MiB or more) that make up a new mesh live on blocks
from a cache: every point array a split extends (``seams.extend_rows``), the
tangent frames and the connectivity copy of :func:`pvtexmap.tangent_frames`,
and the cell offsets and ``vtkOriginalPointIds`` of an output mesh. When the last array on a block
dies, the block is held for the next request of about its size (at most a
quarter larger) instead of being freed. Up to :func:`memory_cache`'s limit of
freed blocks is held, 512 MiB by default or the ``PVTEXMAP_MEMORY_CACHE``
environment variable (MiB) read at import; the oldest are freed first. A
limit of 0 frees every block as its arrays die, as numpy's own arrays are.
Nothing else changes: the arrays are plain numpy arrays (``tracemalloc``
traces them as it traces numpy's), and the VTK arrays made from them share
their memory as they share numpy's.
"""

from __future__ import annotations

import os
import warnings
from math import prod
from typing import NamedTuple

import numpy as np

from . import _kernels
from ._checks import as_count

_CACHED = 4 * 2**20  # arrays this large or larger live on cached blocks
_DEFAULT_LIMIT = 512 * 2**20
_ENVIRONMENT = "PVTEXMAP_MEMORY_CACHE"


class MemoryCache(NamedTuple):
    """State of the memory cache (bytes).

    Attributes
    ----------
    limit : int
        Most bytes of freed blocks held for reuse.
    held : int
        Bytes of freed blocks held now.
    in_use : int
        Bytes of blocks that live arrays are on.
    """

    limit: int
    held: int
    in_use: int


def empty(shape, dtype):
    """``np.empty(shape, dtype)``, on a cached block from 4 MiB up.

    Parameters
    ----------
    shape : int or tuple of int
    dtype : numpy dtype

    Returns
    -------
    ndarray
        C-contiguous, uninitialized.

    Examples
    --------
    >>> from pvtexmap.memory import empty
    >>> empty((3, 2), "float32").shape, empty(2**21, "int64").flags.c_contiguous
    ((3, 2), True)
    """
    dtype = np.dtype(dtype)
    shape = (int(shape),) if np.ndim(shape) == 0 else tuple(int(k) for k in shape)
    nbytes = prod(shape) * dtype.itemsize
    if nbytes < _CACHED:
        return np.empty(shape, dtype)
    return _kernels.cached_block(nbytes).view(dtype).reshape(shape)


def memory_cache(limit=None):
    """The memory cache's state, after setting its limit when ``limit`` is given.

    See the module notes (:mod:`pvtexmap.memory`): freed blocks of pvtexmap's
    large arrays are held, up to ``limit`` bytes, so the next call reuses
    memory the process already has instead of faulting new pages in.

    Parameters
    ----------
    limit : int, optional
        Most bytes of freed blocks to hold (0: hold none, and free what is
        held now). The default is 512 MiB, or the ``PVTEXMAP_MEMORY_CACHE``
        environment variable in MiB.

    Returns
    -------
    MemoryCache
        ``(limit, held, in_use)`` in bytes.

    Examples
    --------
    >>> import pvtexmap
    >>> old = pvtexmap.memory_cache().limit
    >>> pvtexmap.memory_cache(0).held
    0
    >>> pvtexmap.memory_cache(old).limit == old
    True
    """
    if limit is not None:
        _kernels.cache_limit(as_count(limit, "limit", low=0, high=2**62))
    return MemoryCache(*_kernels.cache_state())


def _limit_from_environment():
    """The limit ``PVTEXMAP_MEMORY_CACHE`` asks for (MiB), else the default (bytes)."""
    text = os.environ.get(_ENVIRONMENT)
    if text is None:
        return _DEFAULT_LIMIT
    try:
        mib = float(text)
    except ValueError:
        mib = -1.0
    if not 0 <= mib < 2**40:  # NaN and inf too
        warnings.warn(f"{_ENVIRONMENT}={text!r} is not a size in MiB (0 up to 2**40); "
                      f"the memory cache holds {_DEFAULT_LIMIT // 2**20} MiB", stacklevel=2)
        return _DEFAULT_LIMIT
    return int(mib * 2**20)


_kernels.cache_limit(_limit_from_environment())
