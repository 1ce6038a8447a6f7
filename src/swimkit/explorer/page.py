"""The explorer page: the template, its script and style, and the packed data, in one HTML string.

The page loads nothing: the script (``explorer.js``, vanilla JavaScript and canvas), the style
and the data (``<script type="application/json">``) are inlined.
"""

from __future__ import annotations

import html
import json
from importlib import resources


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def render_page(packed: dict) -> str:
    """The HTML of the page for ``packed`` (:func:`swimkit.explorer.data.pack`)."""
    data = json.dumps(packed, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    page = _asset("page.html")
    for key, text in (("{{TITLE}}", html.escape(f"swimkit explorer: {packed['label']}")),
                      ("{{STYLE}}", _asset("explorer.css")), ("{{DATA}}", data),
                      ("{{SCRIPT}}", _asset("explorer.js").replace("</", "<\\/"))):
        page = page.replace(key, text, 1)
    return page
