"""``GraspViewer``: grasps and workspace slices in a meshcat page, served on 127.0.0.1 only."""

from __future__ import annotations

import atexit
import dataclasses
import html
import io
import sys
from pathlib import Path
from typing import TextIO

import numpy as np

from ..errors import InvalidInput, ParallelGraspError
from ..files import atomic_write
from ..kinematics import as_batch, check_rotations, resolve_method, transforms_to_poses
from ..model import HandModel, load_hand
from ..statics import (
    PAPER_LOAD,
    ContactModel,
    Design,
    Load,
    check_contact,
    check_torque_limit,
    hand_actuation,
    hand_contact,
    hand_design,
)
from ..stiffness import actuator_models, grasp_stability
from ..workspace import WorkspaceResult, home_pose
from . import panel, scene, tracks
from .colouring import COLOURS, CloudColours, cloud_colours
from .notebook import DEFAULT_HEIGHT, NotebookCell, frame_html
from .sequence import (
    GraspSequence,
    browse_indices,
    central_frame,
    path_frames,
    pose_frames,
    workspace_frames,
)
from .server import DEFAULT_PORT, ViewerServer
from .window import SceneWindow, import_meshcat

DEFAULT_MAX_FRAMES = 200
HAND_NODE = "hand"


class GraspViewer:
    """Browse the grasps of a hand in a meshcat page.

    The page shows the hand (Pinocchio's meshcat visualizer with the model's primitive
    geometry and colours), the object, at each contact its friction cone (half-angle atan mu
    about the inward normal, drawn on the finger's side: the arrow of a force pushing on the
    contact lies inside it exactly when the force is in the cone; red where the finger's cable
    would have to push) and each fingertip force as an arrow (red outside its cone).
    :meth:`show_workspace` adds the slice as a point cloud and a panel that steps through its
    configurations; the panel reads the current pose, torques and feasibility.

    Args:
        hand: the hand (the paper's when omitted).
        design: springs, ratio, mu (the model's when omitted).
        load: external wrench on the object.
        method: ``"auto"``, ``"closed_form"`` or ``"pinocchio"``, for :meth:`show`.
        joint_limits: :meth:`show` respects the model's joint limits.
        actuation: ``"cable"`` or ``"full"``, as for :func:`parallelgrasp.map_workspace`.
        torque_limit: per-actuator limit on |actuation torque| for :meth:`show`.
        contact: the contact model (the hand's own when omitted).
        actuator_model: what the actuators do when the object moves
            (:func:`parallelgrasp.stiffness.actuator_models`); given, the panel says whether a
            grasp of :meth:`show` is stable (a workspace brings its own stability).
        serve: start the server (127.0.0.1 only); ``False`` only records the scene, for
            :meth:`export` and :meth:`static_html`.
        port: first web port to try; when busy, the next free one is used (see :attr:`url`).
        max_frames: the most configurations :meth:`show_workspace` lets the page step through.
        messages: where messages go (an unreachable pose); standard error by default.

    Attributes:
        hand, design, load, method, joint_limits: what grasps are computed with (a shown
            workspace brings its own design, load and method).
        server: the server process (``None`` when not serving).
        frames: the configurations the page shows now.
        layout: sizes and camera of the page.
    """

    def __init__(
        self,
        hand: HandModel | None = None,
        design: Design | None = None,
        load: Load = PAPER_LOAD,
        *,
        method: str = "auto",
        joint_limits: bool = True,
        actuation: str = "cable",
        torque_limit: float | None = None,
        contact: ContactModel | None = None,
        actuator_model: object = None,
        serve: bool = True,
        port: int = DEFAULT_PORT,
        max_frames: int = DEFAULT_MAX_FRAMES,
        messages: TextIO | None = None,
    ) -> None:
        self.hand = hand if hand is not None else load_hand()
        self.design = design if design is not None else hand_design(self.hand)
        self.load = load
        self.method = resolve_method(self.hand, method)
        self.joint_limits = bool(joint_limits)
        hand_actuation(self.hand, actuation)  # validates the name
        self.actuation = actuation
        self.torque_limit = check_torque_limit(torque_limit)
        self.contact = hand_contact(self.hand) if contact is None else check_contact(contact)
        self.actuator_model = actuator_model
        if actuator_model is not None:  # refused here, not at the first pose
            actuator_models(actuator_model, hand_actuation(self.hand, actuation))
        if int(max_frames) < 1:
            raise InvalidInput("max_frames", f"need at least 1 configuration, got {max_frames}")
        self.max_frames = int(max_frames)
        self._messages = messages
        self.server: ViewerServer | None = None
        self.window: SceneWindow | None = None
        self.frames: GraspSequence | None = None
        self.layout = scene.layout_for(self.hand, home_pose(self.hand)[2], beside=False)
        self._workspace: WorkspaceResult | None = None
        self._torque_range: tuple[float, float] | None = None
        self._colours = CloudColours(COLOURS["torque"])
        self._force_scale: float | None = None
        try:
            if serve:
                self.server = ViewerServer(port)
            self.window = SceneWindow(
                self.server.zmq_url if self.server else None,
                self.server.web_url if self.server else None,
            )
            self._build_scene()
        except BaseException:
            self.close()
            raise
        atexit.register(self.close)

    @property
    def url(self) -> str | None:
        """The page's address, ``http://127.0.0.1:PORT/static/``; ``None`` when not serving."""
        return self.server.web_url if self.server is not None else None

    def show(self, pose: object, rotation: object | None = None) -> GraspSequence | None:
        """Show one grasp: the hand, object, cones and arrows at an object pose.

        A shown workspace's cloud stays, with its marker at this pose.

        Args:
            pose: ``(6,)`` ``[px, py, pz, yaw, pitch, roll]`` (palm frame, rad), or the
                position ``(3,)`` when ``rotation`` is given.
            rotation: ``(3, 3)`` object orientation, palm from object.

        Returns:
            The shown configuration; ``None`` when the pose is outside the kinematic
            workspace: then a message says why and the page keeps what it showed.
        """
        if rotation is None:
            poses = as_batch(pose, "pose", (6,))
        else:
            position = as_batch(pose, "position", (3,))
            poses = transforms_to_poses(position, check_rotations(rotation))
        if len(poses) != 1:
            raise InvalidInput("pose", f"show() takes one pose, got {len(poses)}")
        frames, reasons = pose_frames(
            self.hand,
            poses,
            self.method,
            self.joint_limits,
            self.design,
            self.load,
            actuation=self.actuation,
            torque_limit=self.torque_limit,
            contact=self.contact,
        )
        if frames is None:
            values = ", ".join(f"{v:.4g}" for v in poses[0])
            self._say(
                f"pose [{values}] is outside the kinematic workspace: {'; '.join(reasons)}. "
                "The page keeps showing what it showed."
            )
            return None
        if self._force_scale is None:
            self._force_scale = tracks.force_scale(frames, self.layout.force_length)
        self._display(self._with_stability(frames), 0, "grasp")
        return frames

    def show_workspace(
        self,
        result: WorkspaceResult,
        frames: object | None = None,
        start: int | None = None,
        colour: str = "torque",
    ) -> GraspSequence:
        """Show a workspace slice: its point cloud and its configurations to browse.

        Args:
            result: from :func:`parallelgrasp.map_workspace`, for this viewer's hand.
            frames: slice indices of the configurations to browse; by default at most
                ``max_frames`` reachable poses on a regular sub-grid of the slice.
            start: index into the browsed configurations shown first; by default the
                feasible one nearest the slice's centre.
            colour: what colours the feasible poses (:data:`COLOURS`): ``"torque"`` their
                max |actuation torque|, ``"margin"`` their force disturbance margin (then
                the panel also shows each configuration's force and moment margins),
                ``"stability"`` (a map made with actuator models) the stable ones their
                stability margin, the unstable ones their own colour. With actuator models
                the panel says whether each configuration is stable, and its margin.

        Returns:
            The browsed configurations.
        """
        if not isinstance(result, WorkspaceResult):
            raise InvalidInput("result", f"expected a WorkspaceResult, got {type(result).__name__}")
        joints = result.grasps.joint_angles.shape[1]
        if joints != self.hand.joint_count:
            raise InvalidInput(
                "result",
                f"mapped for a hand with {joints} joints, the viewer's has {self.hand.joint_count}",
            )
        if frames is None:
            frames = browse_indices(result.slice.grid_shape, result.kinematic, self.max_frames)
        shown = workspace_frames(result, frames)
        colours, shown = cloud_colours(result, shown, colour)
        if start is None:
            start = central_frame(result, shown)
        elif not 0 <= int(start) < shown.count:
            raise InvalidInput("start", f"expected 0..{shown.count - 1}, got {start}")
        self.design, self.load = result.design, result.load
        self.method, self.joint_limits = result.method, result.joint_limits
        self._workspace = result
        self.layout = scene.layout_for(
            self.hand, home_pose(self.hand)[2], beside=result.slice.name == "orientation"
        )
        scene.place_camera(self.visualizer, self.layout)
        scene.draw_contacts(self.visualizer, self.hand, self.layout, self.design.friction)
        self._colours = colours
        self._torque_range = scene.draw_workspace(
            self.visualizer, result, self.layout, colours.values, colours.unstable
        )
        self._force_scale = tracks.force_scale(shown, self.layout.force_length)
        self._display(shown, int(start), panel.slice_title(result))
        return shown

    def show_path(self, path, start: int = 0) -> GraspSequence:
        """Play a manipulation path: one configuration a step, with meshcat's animation.

        Hand, object, cones and force arrows follow the steps (play, scrub or step with the
        panel, whose numbers follow the step); steps without a grasp are left out.

        Args:
            path: a :class:`parallelgrasp.manipulation.ManipulationPath` of this hand.
            start: the step shown first.

        Returns:
            The configurations played.
        """
        frames, rows = path_frames(self.hand, path)
        first = int(np.clip(np.searchsorted(rows, int(start)), 0, rows.size - 1))
        self.design, self.load = path.conditions.design, path.conditions.load
        self._force_scale = tracks.force_scale(frames, self.layout.force_length)
        steps = path.count - 1
        status = "reached" if path.reached else "not reached"
        title = f"{path.planner} path, {steps} steps (step bound {path.step_bound:.3g}), {status}"
        labels = [f"step {int(r)} of {steps}" for r in rows]
        self._display(frames, first, title, labels)
        return frames

    def show_simulation(self, hold, statics, row: int = 0) -> GraspSequence:
        """Play a simulated hold (:func:`parallelgrasp.physics.simulate_hold`) of a grasp.

        The animation steps through the run (at most ``max_frames`` configurations); the
        panel shows each step's contact forces and each contact's state.

        Args:
            hold: the run, of this hand.
            statics: the statics of the grasp simulated; ``row`` its row.
            row: the statics row.

        Returns:
            The configurations played.
        """
        from .simulation import simulation_frames, simulation_title

        if hold.joint_angles.shape[1] != self.hand.joint_count:
            raise InvalidInput("hold", "the run is of another hand")
        frames, labels = simulation_frames(self.hand, hold, statics, row, self.max_frames)
        self._force_scale = tracks.force_scale(frames, self.layout.force_length)
        self._display(frames, 0, simulation_title(hold), labels)
        return frames

    def static_html(self) -> str:
        """The page as one self-contained HTML document (it needs no server, no network)."""
        return self.window.get_scene()

    def notebook_cell(self, height: int = DEFAULT_HEIGHT) -> NotebookCell:
        """The page as it is now, to show in a Jupyter notebook cell.

        Make it the cell's last expression (or pass it to ``IPython.display.display``): the
        cell shows the whole page (hand, cones, forces, point cloud, slider, panel) in an
        inline frame that holds the page itself, so the saved notebook shows it with no
        server. Later changes to the viewer need a new cell.

        Args:
            height: the frame's height [px].
        """
        return NotebookCell(self.static_html(), height)

    def export(self, path: str | Path) -> Path:
        """Write :meth:`static_html` to ``path`` (a ``.html`` file) and return the path."""
        target = Path(path)
        if target.suffix.lower() not in (".html", ".htm"):
            raise InvalidInput("export", f"expected a .html file name, got {str(path)!r}")
        try:
            page = self.static_html().encode("utf-8")
            atomic_write(target, lambda stream: stream.write(page))  # never half a page
        except OSError as e:
            raise InvalidInput("export", f"cannot write {path}: {e.strerror}") from e
        return target

    def close(self) -> None:
        """Stop the server (by its process id) and close the connection; safe to repeat."""
        atexit.unregister(self.close)
        if self.window is not None:
            self.window.close()
        if self.server is not None:
            self.server.stop()

    def __enter__(self) -> GraspViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _repr_html_(self) -> str:  # a notebook shows the live page, or the recorded one
        if self.url is not None:
            return frame_html(f'src="{html.escape(self.url, quote=True)}"')
        return self.notebook_cell().html()

    # -----------------------------------------------------------------------------------------

    def _say(self, text: str) -> None:
        stream = self._messages if self._messages is not None else sys.stderr
        print(f"parallelgrasp viewer: {text}", file=stream, flush=True)

    def _build_scene(self) -> None:
        import pinocchio as pin
        from pinocchio.visualize import MeshcatVisualizer

        self.visualizer = import_meshcat().Visualizer(window=self.window)
        visual_model = pin.buildGeomFromUrdfString(
            self.hand.model, self.hand.urdf, pin.GeometryType.VISUAL,
            package_dirs=list(self.hand.package_dirs),
        )  # fmt: skip
        self._pinocchio = MeshcatVisualizer(self.hand.model, None, visual_model)
        self._pinocchio.initViewer(viewer=self.visualizer)
        self._pinocchio.loadViewerModel(HAND_NODE)
        scene.draw_background(self.visualizer)
        scene.place_camera(self.visualizer, self.layout)
        scene.draw_contacts(self.visualizer, self.hand, self.layout, self.design.friction)
        saved, self._messages = self._messages, io.StringIO()
        try:  # the home grasp when the hand reaches it, else the model's neutral pose
            home = self.show(home_pose(self.hand))
        except ParallelGraspError:  # e.g. a hand whose statics the solver does not handle
            home = None
        finally:
            self._messages = saved
        if home is None:
            self._pinocchio.display(pin.neutral(self.hand.model))

    def _with_stability(self, frames: GraspSequence) -> GraspSequence:
        """A shown pose's stability under the viewer's actuator models (feasible grasps)."""
        if self.actuator_model is None or not frames.statics.feasible.all():
            return frames
        models = actuator_models(self.actuator_model, frames.statics.actuation)
        stability = grasp_stability(frames.statics, models)
        return dataclasses.replace(
            frames, stable=stability.stable, stability_margin=stability.margin
        )

    def _display(
        self, frames: GraspSequence, start: int, title: str, labels: list[str] | None = None
    ) -> None:
        self.frames = frames
        node_tracks = tracks.contact_tracks(self.hand, frames, self.layout, self._force_scale)
        if self._workspace is not None:
            node_tracks += tracks.workspace_tracks(self._workspace.slice.name, self.layout, frames)
        tracks.send_frames(self.visualizer, self._pinocchio, self.hand, frames, node_tracks, start)
        legend = panel.legend_html(
            self.design,
            self.load,
            self._workspace.slice.name if self._workspace is not None else None,
            self._torque_range,
            1.0 / self._force_scale,
            tracks.MAX_ARROW * self.layout.force_length,
            self._colours.label,
            cables=bool(hand_actuation(self.hand, self.actuation).pull_only.any()),
            unstable=self._colours.unstable is not None,
        )
        labels = labels or [None] * frames.count
        texts = [panel.frame_html(self.hand, frames, k, labels[k]) for k in range(frames.count)]
        target = float(self.layout.camera_target[0])
        control = panel.browse_control(
            title, texts, legend, tracks.FRAMES_PER_SECOND, start, target
        )
        self.window.send(control)
