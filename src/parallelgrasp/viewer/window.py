"""The viewer's meshcat window: it records the scene and forwards it to a live server.

meshcat's ``Visualizer`` sends every command through a *window*; :class:`SceneWindow` plays
that role. It mirrors the scene tree the way the server does (objects, transforms, properties,
the animation and the page controls), so that :meth:`SceneWindow.get_scene` builds the static
page locally, with no server and no network.
"""

from __future__ import annotations

import base64
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from ..errors import ParallelGraspError

CONTROL_COMMANDS = ("set_control", "delete_control")
REPLY_TIMEOUT_MS = 15000  # a live server answers each command in milliseconds


class ViewerConnectionError(ParallelGraspError):
    """The viewer's server stopped answering."""

    def __init__(self, detail: str) -> None:
        self.detail = detail
        super().__init__(f"viewer: {detail}")


@dataclass(frozen=True)
class SetControl:
    """A control in the page: meshcat's ``set_control``, a slider with a JavaScript callback.

    The page evaluates the callback source once, when the command arrives.

    Attributes:
        name: the control's label in the controls panel.
        callback: JavaScript source evaluating to a function of the slider value.
        value, minimum, maximum, step: the slider.
    """

    name: str
    callback: str
    value: float
    minimum: float
    maximum: float
    step: float = 1.0

    def lower(self) -> dict[str, object]:
        """The command as meshcat's page expects it."""
        return {
            "type": "set_control",
            "name": self.name,
            "callback": self.callback,
            "value": self.value,
            "min": self.minimum,
            "max": self.maximum,
            "step": self.step,
        }


def import_meshcat():
    """Import meshcat (quietly: it imports a module pyzmq deprecates), with an install hint."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        try:
            import meshcat
            import meshcat.servers.tree  # noqa: F401 - the scene tree used below
        except ImportError as e:
            raise ImportError(
                "the grasp viewer needs meshcat: pip install 'meshcat>=0.3.2,<0.4'"
            ) from e
    return meshcat


def _pack(lowered: dict[str, object]) -> bytes:
    import umsgpack

    return umsgpack.packb(lowered)


def _path_entries(path: str) -> list[str]:
    return [part for part in path.split("/") if part]


class SceneWindow:
    """A meshcat window recording the scene; with ``zmq_url`` it also drives a live server.

    Args:
        zmq_url: the server's command socket, or ``None`` to record only.
        web_url: the page of the live server (``None`` without one).
    """

    def __init__(self, zmq_url: str | None = None, web_url: str | None = None) -> None:
        import_meshcat()
        from meshcat.servers.tree import SceneTree

        self.zmq_url = zmq_url
        self.web_url = web_url
        self.tree = SceneTree()
        self.controls: dict[str, bytes] = {}
        self._socket = None
        if zmq_url is not None:
            import zmq

            self._socket = zmq.Context.instance().socket(zmq.REQ)
            self._socket.setsockopt(zmq.RCVTIMEO, REPLY_TIMEOUT_MS)
            self._socket.setsockopt(zmq.SNDTIMEO, REPLY_TIMEOUT_MS)
            self._socket.setsockopt(zmq.LINGER, 0)
            self._socket.connect(zmq_url)

    # meshcat's Visualizer calls these
    def send(self, command) -> None:
        """Record a meshcat command (``SetObject``, ``SetTransform``, ...) and forward it."""
        lowered = command.lower()
        kind = lowered["type"]
        key = lowered["name"] if kind in CONTROL_COMMANDS else lowered["path"]
        data = _pack(lowered)
        self._record(kind, key, lowered, data)
        if self._socket is not None:
            self._request([kind.encode(), key.encode(), data])

    def _request(self, frames: list[bytes]) -> bytes:
        import zmq

        try:
            self._socket.send_multipart(frames)
            return self._socket.recv()
        except zmq.error.Again as e:
            raise ViewerConnectionError(
                f"the server at {self.zmq_url} did not answer within {REPLY_TIMEOUT_MS / 1000:g} s"
            ) from e

    def _record(self, kind: str, key: str, lowered: dict, data: bytes) -> None:
        from meshcat.servers.tree import SceneTree, find_node

        if kind == "set_control":
            self.controls[key] = data
            return
        if kind == "delete_control":
            self.controls.pop(key, None)
            return
        entries = _path_entries(key)
        if kind == "delete":
            if not entries:
                self.tree = SceneTree()
                self.controls.clear()
            else:
                parent = find_node(self.tree, entries[:-1])
                parent.pop(entries[-1], None)
            return
        node = find_node(self.tree, entries)
        if kind == "set_object":
            node.object = data
            node.properties = []
        elif kind == "set_transform":
            node.transform = data
        elif kind == "set_property":
            # keep the last value of each property only: the page applies them in order
            name = lowered["property"]
            node.properties = [p for p in node.properties if p[0] != name] + [(name, data)]
        elif kind == "set_animation":
            node.animation = data

    def get_scene(self) -> str:
        """The self-contained page of the current scene."""
        properties = {id(n): [d for _, d in n.properties] for n in _walk(self.tree)}
        return page_html(scene_messages(self.tree, self.controls.values(), properties))

    def close(self) -> None:
        """Close the connection to the server (the server itself is not stopped here)."""
        if self._socket is not None:
            self._socket.close(linger=0)
            self._socket = None

    # unused by the viewer, present for meshcat's Visualizer interface
    def connect_zmq(self) -> None:
        """Nothing to do: the socket is connected on construction."""

    def open(self) -> SceneWindow:
        """Open the live page in the system's browser."""
        import webbrowser

        if self.web_url:
            webbrowser.open(self.web_url, new=2)
        return self


def _walk(tree):
    yield tree
    for child in tree.values():
        yield from _walk(child)


def scene_messages(
    tree, controls: Iterable[bytes] = (), properties: dict[int, list[bytes]] | None = None
) -> list[bytes]:
    """The commands that rebuild a scene, in the order a page must apply them.

    Objects, their properties and transforms first (parents before children), then the
    animation (it binds to the objects), then the controls (their script drives the animation).

    Args:
        tree: a meshcat ``SceneTree``.
        controls: packed ``set_control`` commands.
        properties: packed ``set_property`` commands per node id, when the tree stores them
            in another form.
    """
    messages: list[bytes] = []
    animations: list[bytes] = []
    for node in _walk(tree):
        if node.object is not None:
            messages.append(node.object)
        messages.extend(properties[id(node)] if properties is not None else node.properties)
        if node.transform is not None:
            messages.append(node.transform)
        if node.animation is not None:
            animations.append(node.animation)
    return messages + animations + list(controls)


PAGE_TEMPLATE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{viewer_js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = [{commands}];
  for (var i = 0; i < commands.length; i++) {{
    var text = atob(commands[i]);
    var bytes = new Uint8Array(text.length);
    for (var j = 0; j < text.length; j++) bytes[j] = text.charCodeAt(j);
    viewer.handle_command_bytearray(bytes);
  }}
}})();
</script>
</body>
</html>
"""


def viewer_script() -> str:
    """The bundled meshcat viewer script (three.js and the scene protocol), ~850 kB."""
    meshcat = import_meshcat()
    return (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(
        encoding="utf-8"
    )


def page_html(messages: Iterable[bytes], title: str = "parallelgrasp grasp viewer") -> str:
    """A page holding meshcat's viewer script and the scene: it needs no server, no network.

    The commands are decoded and applied synchronously, in order.
    """
    viewer_js = viewer_script()
    commands = ",\n".join(f'"{base64.b64encode(m).decode("ascii")}"' for m in messages)
    return PAGE_TEMPLATE.format(title=title, viewer_js=viewer_js, commands=commands)
