"""The applications built on manifit: the command line (:mod:`.cli`), curve files
(:mod:`.io`), manifold specs (:mod:`.specs`), the demo and its data (:mod:`.demo`,
:mod:`.data`), the reproduction of the paper by section (:mod:`.reproduce`),
pictures (:mod:`.plot`, public as :mod:`manifit.plot`) and Dask
(:mod:`.dask`, public as :mod:`manifit.dask`).

The core never imports this package; ``import manifit`` loads it only when
one of its names (``manifit.load``, ``manifit.save``, ``manifit.plot``) is used.
"""

__all__ = []
