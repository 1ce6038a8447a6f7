"""Small pieces every command uses: JSON output, the Agg backend, the figure check."""

from __future__ import annotations

from pathlib import Path

FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def emit_json(record: dict, path: Path | None = None) -> None:
    """Print ``record`` as JSON (with the run's time in its provenance), or write it to ``path``
    (no time stamp: the same run gives the same file)."""
    from ..provenance import to_json

    if path is None:
        print(to_json(record, stamp=True))
    else:
        Path(path).write_text(to_json(record) + "\n")


def use_agg() -> None:
    """Figures go to files: matplotlib's non-interactive backend, selected by the CLI only."""
    import matplotlib

    matplotlib.use("Agg")
