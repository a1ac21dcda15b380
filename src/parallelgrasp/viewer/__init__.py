"""Grasp browser in a meshcat web page, served on 127.0.0.1 only (meshcat is imported lazily)."""

from .chromium import BrowserError, find_chromium, screenshot
from .grasp_viewer import GraspViewer
from .notebook import NotebookCell
from .sequence import GraspSequence, browse_indices
from .server import ViewerServer, ViewerServerError
from .window import ViewerConnectionError

__all__ = [
    "BrowserError",
    "GraspSequence",
    "GraspViewer",
    "NotebookCell",
    "ViewerConnectionError",
    "ViewerServer",
    "ViewerServerError",
    "browse_indices",
    "find_chromium",
    "screenshot",
]
