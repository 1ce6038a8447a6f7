"""The explorer: one self-contained HTML page to draw a gait on the height function and read its
predicted displacement (``swimkit explore``; docs/explorer.md).

:mod:`.data` computes what the page shows (fields in the chosen frame, presets, emergent loops)
and packs it; :mod:`.page` writes the page (template, script and data inlined).
"""

from .data import ExplorerConfig, ExplorerData, build, pack, periodic_second_derivatives
from .page import render_page

__all__ = ["ExplorerConfig", "ExplorerData", "build", "pack", "periodic_second_derivatives", "render_page"]
