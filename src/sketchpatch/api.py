"""The Python API: load an ST model, stylize an image.

A facade of the stylization engine, :mod:`sketchpatch.inference.stylizer`: :class:`Stylizer`
holds a trained seamless-translation generator and restyles whole sketches
of any size with it (paper Sec. 3.3: hybrid quilting over overlapping 64 px patches). The
command line (``python -m sketchpatch.stylize method=st``) stylizes every file through
:meth:`Stylizer.stylize_ink`, the same per-sketch function :meth:`Stylizer.stylize` calls, so
the two give the same pixels for the same model and settings.

Images go in and come out black on white; which imports torch needs and when: see the
engine's module.

Example (an untrained tiny model, so the strokes come out as noise; use
``Stylizer.from_pretrained("hatched")`` or ``Stylizer.from_checkpoint("last.ckpt")``):

>>> import tempfile
>>> from pathlib import Path
>>> import numpy as np
>>> import torch
>>> from sketchpatch.api import Stylizer
>>> from sketchpatch.nn import ResnetGenerator
>>> tmp = Path(tempfile.mkdtemp())
>>> _ = torch.manual_seed(0)
>>> tiny = Stylizer(ResnetGenerator(ngf=4, n_blocks=1), {"generator": {"ngf": 4, "n_blocks": 1}})
>>> tiny.save(tmp / "tiny.ckpt")
>>> stylizer = Stylizer.from_checkpoint(tmp / "tiny.ckpt", backend="eager")
>>> sketch = np.full((96, 128), 255, np.uint8)  # white paper
>>> sketch[40:56, 10:120] = 0                    # one black stroke
>>> out = stylizer.stylize(sketch, order="bfs", frames=True)
>>> out.to_array().shape, out.to_array().dtype   # black on white, the input's canvas
((96, 128), dtype('uint8'))
>>> out.image.mode, out.image.size                # the same pixels as a PIL image
('L', (128, 96))
>>> out.patches, len(out.frames)                 # patches translated; wavefront frames
(8, 7)
>>> out.save(tmp / "styled.png")                 # the PNG the command line writes
"""

from sketchpatch.data.io import read_image
from sketchpatch.inference.stylizer import StylizedImage, Stylizer

__all__ = ["Stylizer", "StylizedImage", "read_image"]
