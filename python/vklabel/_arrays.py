"""numpy when it is installed, the library's own buffers when it is not."""
try:
    import numpy
    numpy.ndarray  # an empty folder named numpy on the path is no numpy
except (ImportError, AttributeError):  # the renderer and jobs work without numpy (tools/bench_python_render.py)
    numpy = None

from vklabel import _core


def asarray(a):
    """A library-made Array as a numpy array (a view, no copy), or the Array itself without numpy."""
    return numpy.asarray(a) if numpy is not None else a


def empty(dtype, shape):
    """An uninitialised array of dtype 'uint8', 'uint16', 'float32' or 'float64'."""
    if numpy is not None:
        return numpy.empty(shape, dtype=dtype)
    return _core.empty({"uint8": "B", "uint16": "H", "float32": "f", "float64": "d"}[dtype], list(shape))


def need_numpy(what):
    if numpy is None:
        raise ImportError(what + " needs numpy (Debian: apt-get install python3-numpy)")
    return numpy
