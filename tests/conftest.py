import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import pytest  # noqa: E402

# A coarser lookup table than the rig's (0.0125 r instead of 0.005 r) keeps the suite
# fast; the exact queries do not depend on its resolution, only their warm start does.
SMALL_RIG_CONFIG = {"rig": {"lookup_table": {"increments": 400}}}


@pytest.fixture(scope="session")
def solver():
    """Inverse solver for the default rig on the coarse table."""
    from psr import lookup
    from psr.inverse import InverseSolver
    from psr.config import rig_from_config

    rig = rig_from_config(SMALL_RIG_CONFIG)
    return InverseSolver(rig, lookup.build(rig))


@pytest.fixture
def drawn(monkeypatch):
    """The figures psr.plotting's functions save, drawn at their own dpi, to inspect."""
    from psr import plotting

    figures = []
    save = plotting._save

    def keep(plt, fig, path):
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        save(plt, fig, path)
        FigureCanvasAgg(fig)  # closing the figure left it without a canvas to draw on
        fig.canvas.draw()
        figures.append(fig)

    monkeypatch.setattr(plotting, "_save", keep)
    return figures
