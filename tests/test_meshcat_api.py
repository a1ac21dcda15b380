"""The parts of meshcat-python the viewer relies on beyond its public API exist as used.

``viewer/server.py`` subclasses meshcat's ``ZMQWebSocketBridge`` (it replaces the constructor
to listen on 127.0.0.1) and so depends on private names; pyproject.toml bounds meshcat to the
versions tested. An upgrade that renames or reshapes one of them fails here, by name, instead
of in a browser test or a user's viewer.
"""

import inspect
import re
import sys
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - a dependency below 3.11
    import tomli as tomllib

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"
# method of ZMQWebSocketBridge -> the parameters the subclass calls or overrides it with
BRIDGE_METHODS = {
    "make_app": ["self"],
    "setup_zmq": ["self", "url"],
    "forward_to_websockets": ["self", "frames"],
    "send_scene": ["self", "websocket"],
    "handle_zmq": ["self", "frames"],
}


def meshcat_requirement() -> Requirement:
    dependencies = tomllib.loads(PYPROJECT.read_text())["project"]["dependencies"]
    return next(Requirement(d) for d in dependencies if Requirement(d).name == "meshcat")


def test_meshcat_is_bounded_above_and_the_installed_version_is_inside_the_bounds():
    requirement = meshcat_requirement()
    assert any(spec.operator == "<" for spec in requirement.specifier), requirement
    assert requirement.specifier.contains(metadata.version("meshcat")), (
        requirement,
        metadata.version("meshcat"),
    )


# meshcat's server module imports an event loop pyzmq deprecates (not ours to fix).
pytestmark = pytest.mark.filterwarnings("ignore:zmq.eventloop.ioloop:DeprecationWarning")


def test_the_bridge_methods_the_viewer_server_uses_exist_with_their_parameters():
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    for name, parameters in BRIDGE_METHODS.items():
        method = getattr(ZMQWebSocketBridge, name, None)
        assert callable(method), name
        assert list(inspect.signature(method).parameters) == parameters, name


def test_the_bridge_keeps_its_state_where_the_subclass_puts_it():
    from meshcat.servers import zmqserver

    # The subclass's constructor sets these attributes instead of the base's; the base's
    # handlers must read the same ones.
    bridge = inspect.getsource(zmqserver.ZMQWebSocketBridge)
    for attribute in ("self.tree", "self.websocket_pool", "self.zmq_socket", "self.app"):
        assert attribute in bridge, attribute
    # A browser that connects is sent the scene through the (overridden) send_scene.
    opened = inspect.getsource(zmqserver.WebSocketHandler.open)
    assert re.search(r"bridge\.websocket_pool\.add\(self\)", opened)
    assert re.search(r"bridge\.send_scene\(self\)", opened)


def test_the_scene_tree_and_animation_names_exist():
    from meshcat.animation import Animation, AnimationClip, AnimationTrack
    from meshcat.servers.tree import SceneTree, find_node, walk

    tree = SceneTree()
    node = find_node(tree, ["meshcat", "hand"])
    for attribute in ("object", "properties", "transform", "animation"):
        assert hasattr(node, attribute), attribute
    assert node in list(walk(tree))
    assert all(callable(c) for c in (Animation, AnimationClip, AnimationTrack))
