"""The grasp viewer inside a Jupyter notebook: the toolkit's page in an inline frame.

meshcat's own ``Visualizer.jupyter_cell()`` frames the live server's page, which shows the
scene but not the toolkit's panel, and shows nothing once the server is gone. Here the cell
holds the self-contained page itself (:meth:`GraspViewer.static_html`: hand, object, cones,
fingertip forces, point cloud, slider and panel) as the frame's ``srcdoc``: a saved notebook
keeps the page in its output and shows it again with no server and no network.
"""

from __future__ import annotations

import html
from dataclasses import dataclass

from ..errors import InvalidInput

DEFAULT_HEIGHT = 600  # [px]


@dataclass(frozen=True)
class NotebookCell:
    """A viewer page to show in a notebook cell (Jupyter calls :meth:`_repr_html_`).

    Attributes:
        page: the self-contained HTML page.
        height: the frame's height [px]; its width is the cell's.
    """

    page: str
    height: int = DEFAULT_HEIGHT

    def __post_init__(self) -> None:
        if not isinstance(self.height, int) or self.height < 1:
            raise InvalidInput("height", f"expected a positive number of pixels, got {self.height}")

    def html(self) -> str:
        """The ``<iframe>`` element holding the page as its ``srcdoc``."""
        return frame_html(f'srcdoc="{html.escape(self.page, quote=True)}"', self.height)

    def _repr_html_(self) -> str:
        return self.html()


def frame_html(source: str, height: int = DEFAULT_HEIGHT) -> str:
    """An ``<iframe>`` of the cell's width with ``source`` (``src="..."`` or ``srcdoc="..."``)."""
    return f'<iframe {source} style="width: 100%; height: {int(height)}px; border: none"></iframe>'
