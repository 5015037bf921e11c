"""The local web demo (``make web`` / ``python -m sketchpatch.web``): upload or draw a sketch,
pick a model, see the result, the quilting GIF and the order picture, download PNG / SVG.

:mod:`sketchpatch.web.app` serves the page; :mod:`sketchpatch.web.headless` drives it in a
headless Chromium (the browser test and the screenshot in docs/web.md).
"""
