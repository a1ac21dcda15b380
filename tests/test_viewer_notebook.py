import html
import io

import pytest

from parallelgrasp import InvalidInput, make_slice, map_workspace
from parallelgrasp.viewer import GraspViewer, NotebookCell

from .builders import paper_hand


def test_a_notebook_cell_holds_the_page_itself():
    hand = paper_hand()
    with GraspViewer(hand, serve=False, messages=io.StringIO(), max_frames=9) as viewer:
        viewer.show_workspace(map_workspace(hand, make_slice(hand, "orientation", 11)))
        cell = viewer.notebook_cell(height=480)
        page = viewer.static_html()
        shown = viewer._repr_html_()
    frame = cell._repr_html_()
    assert frame.startswith('<iframe srcdoc="') and "height: 480px" in frame
    assert html.unescape(frame[len('<iframe srcdoc="') : frame.index('" style=')]) == page
    assert shown == NotebookCell(page).html()  # a recorded viewer shows itself the same way


def test_a_notebook_cell_refuses_a_height_that_is_not_a_pixel_count():
    with pytest.raises(InvalidInput, match="positive number of pixels"):
        NotebookCell("<html></html>", height=0)
