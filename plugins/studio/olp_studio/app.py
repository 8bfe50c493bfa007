"""The viser wiring of the studio: every viser call of olp_studio is in this module.

:class:`StudioApp` builds the scene (block, robots from their URDFs, seams, teaching points)
and the GUI (playback, teaching-point panel, jog, GA convergence, messages) from a
:class:`~olp_studio.state.StudioState`, and forwards each callback to the plain classes
(:class:`~olp_studio.clock.PlaybackClock`, :class:`~olp_studio.jog.Jogger`,
:mod:`olp_studio.panel`). Scene units are metres ({W}, Z up). Node names and GUI labels are
stable: the end-to-end tests find them (``plugins/studio/TESTING.md``).
"""

from __future__ import annotations

import io
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from olp_studio import panel
from olp_studio.clock import SPEEDS, PlaybackClock
from olp_studio.jog import FRAMES, Jogger
from olp_studio.points import TeachPoint, teaching_points

if TYPE_CHECKING:
    from olp_studio.state import RobotView, StudioState

POINT_AXES_M = 0.06
"""Length of a teaching point's axes in the scene, m."""
JOG_STEPS = (0.1, 1.0, 5.0, 10.0, 50.0, 100.0)
"""The jog steps offered, deg or mm per press (a held button repeats at 10 Hz; 100 mm for a gantry)."""


def _rgb255(rgb) -> tuple[int, int, int]:
    return tuple(int(round(255 * c)) for c in rgb)  # type: ignore[return-value]


def _wxyz(r: np.ndarray) -> np.ndarray:
    import viser.transforms as vtf

    return vtf.SO3.from_matrix(np.asarray(r, float)[:3, :3]).wxyz


def _matrix(wxyz, position_m) -> np.ndarray:
    """4×4 pose in mm from a viser quaternion and a position in metres."""
    import viser.transforms as vtf

    t = np.eye(4)
    t[:3, :3] = vtf.SO3(np.asarray(wxyz, float)).as_matrix()
    t[:3, 3] = np.asarray(position_m, float) * 1000.0
    return t


class RobotNode:
    """One robot in the scene: its URDF (``ViserUrdf``) under ``/robots/<name>``, its TCP frame."""

    def __init__(self, server, view: "RobotView") -> None:
        import yourdfpy
        from viser.extras import ViserUrdf

        self.view = view
        root = view.root_world_mm
        self.root = server.scene.add_frame(f"/robots/{view.name}", show_axes=False, wxyz=_wxyz(root),
                                           position=root[:3, 3] / 1000.0)
        urdf = yourdfpy.URDF.load(io.StringIO(view.model.urdf), build_scene_graph=True, load_meshes=True)
        self.urdf = ViserUrdf(server, urdf, root_node_name=f"/robots/{view.name}/urdf")
        names = list(urdf.actuated_joint_names)
        kin = view.solver.kin
        missing = [n for n in kin.robot.joint_names if n not in names]
        if missing:
            from olp_core.errors import UserInputError

            raise UserInputError(f"robot model {kin.robot.name!r}: yourdfpy does not find joints {missing} in its URDF")
        self.order = np.array([list(kin.robot.joint_names).index(n) if n in kin.robot.joint_names else -1
                               for n in names])
        self.scale = np.where(kin.prismatic, 1e-3, np.pi / 180.0)
        self.tcp = server.scene.add_frame(f"/tcp/{view.name}", axes_length=0.12, axes_radius=0.006)

    def show_urdf_deg(self, q_urdf_deg, *, tcp: bool = True) -> None:
        """Pose the robot at URDF joint values (deg/mm) and (``tcp``) move its TCP frame."""
        q = np.asarray(q_urdf_deg, float) * self.scale
        cfg = np.array([q[i] if i >= 0 else 0.0 for i in self.order])
        self.urdf.update_cfg(cfg)
        if not tcp:
            return
        kin = self.view.solver.kin
        t = self.view.solver.tcp_world(kin.to_controller(np.asarray(q_urdf_deg, float)))
        self.tcp.wxyz, self.tcp.position = _wxyz(t), t[:3, 3] / 1000.0


@dataclass
class SceneNodes:
    """What :func:`build_scene` made: the robots, the teaching points' handle (None without
    points) and the seam labels."""

    robots: dict[str, RobotNode]
    points: Any
    labels: list[Any]


def build_scene(server, state: "StudioState", points: list[TeachPoint]) -> SceneNodes:
    """The 3D scene (shared by the live studio and the HTML replay): floor grid, block, seams
    with their order labels, teaching points as clickable axes, robots."""
    server.scene.set_up_direction("+z")
    mesh = state.block_mesh_m()
    lo, hi = _bounds_m(state, mesh)
    span = float(max(hi[0] - lo[0], hi[1] - lo[1], 2.0))
    centre = (lo + hi) / 2.0
    height = float(max(hi[2], 1.0))
    server.initial_camera.look_at = (float(centre[0]), float(centre[1]), float(centre[2]))
    server.initial_camera.position = (float(centre[0]) + 0.55 * span, float(centre[1]) - 0.75 * span,
                                      float(centre[2]) + 0.45 * span + 0.5 * height)
    server.scene.add_grid("/floor", width=span * 1.6, height=span * 1.6, cell_size=0.5, section_size=1.0,
                          position=(float(centre[0]), float(centre[1]), 0.0))
    if mesh is not None:
        mesh.visual.face_colors = np.tile(np.array([158, 168, 184, 255], np.uint8), (len(mesh.faces), 1))
        server.scene.add_mesh_trimesh("/block", mesh)
    segs, cols, labels = [], [], []
    for s in state.seam_views:
        p = s.path_mm / 1000.0
        if len(p) >= 2:
            segs.extend(np.stack([p[:-1], p[1:]], axis=1))
            cols.extend([[_rgb255(s.rgb)] * 2] * (len(p) - 1))
        if len(p):
            mid = p[len(p) // 2]
            labels.append(server.scene.add_label(f"/seams/labels/{_node(s.id)}", s.label,
                                                 position=tuple(mid + [0, 0, 0.03]), font_screen_scale=0.6))
    if segs:
        server.scene.add_line_segments("/seams/lines", np.asarray(segs, np.float32), np.asarray(cols, np.uint8),
                                       thickness=6.0, thickness_units="screen")
    handle = None
    if points:
        from olp_core.simulate import pose_of_point

        class _P:  # pose_of_point wants .position and .rpy_deg
            def __init__(self, tp: TeachPoint) -> None:
                self.position, self.rpy_deg = tp.position_mm, tp.rpy_deg

        poses = np.array([pose_of_point(_P(p)) for p in points])
        handle = server.scene.add_batched_axes("/points", np.array([_wxyz(t) for t in poses]), poses[:, :3, 3] / 1000.0,
                                      axes_length=POINT_AXES_M, axes_radius=POINT_AXES_M / 12.0)
    return SceneNodes({r.name: RobotNode(server, r) for r in state.robots}, handle, labels)


def _bounds_m(state: "StudioState", mesh) -> tuple[np.ndarray, np.ndarray]:
    pts = [mesh.vertices] if mesh is not None else []
    pts += [s.path_mm / 1000.0 for s in state.seam_views if len(s.path_mm)]
    pts += [r.root_world_mm[:3, 3][None] / 1000.0 for r in state.robots]
    a = np.concatenate(pts) if pts else np.zeros((1, 3))
    return a.min(axis=0), a.max(axis=0)


def _node(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


class StudioApp:
    """The live studio of ``state`` on ``host:port`` (see the module docstring)."""

    def __init__(self, state: "StudioState", host: str = "127.0.0.1", port: int = 8080, *, verbose: bool = False):
        import viser

        self.state = state
        self.server = viser.ViserServer(host=host, port=port, verbose=verbose)
        self.clock = PlaybackClock(state.samples, state.dt_s)
        self.points = teaching_points(state)
        self.lock = threading.RLock()
        self._syncing = False
        self._stop = threading.Event()
        self.scene_nodes = build_scene(self.server, state, self.points)
        self.nodes, self.points_handle = self.scene_nodes.robots, self.scene_nodes.points
        self.joggers = {r.name: Jogger(r.solver, r.controller_at(0), state.world_object_mm) for r in state.robots}
        self.selected_point: TeachPoint | None = None
        self.frames_shown = 0
        """Samples shown by playback so far (the bench's frame counter)."""
        self._gui()
        if self.points_handle is not None:
            self.points_handle.on_click(self._on_point_click)
        self.show_sample(0)
        self._thread = threading.Thread(target=self._play_loop, name="olp-studio-playback", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------------ info
    @property
    def url(self) -> str:
        return f"http://{self.server.get_host()}:{self.server.get_port()}"

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.server.stop()

    # ------------------------------------------------------------------ GUI
    def _gui(self) -> None:
        gui, st = self.server.gui, self.state
        tabs = gui.add_tab_group()
        with tabs.add_tab("Playback"):
            self.time_slider = gui.add_slider("time (s)", 0.0, max(self.clock.duration_s, st.dt_s), st.dt_s, 0.0)
            self.play_button = gui.add_button("Play")
            back, fwd = gui.add_button("step back"), gui.add_button("step forward")
            self.speed = gui.add_dropdown("speed", tuple(f"{s:g}x" for s in SPEEDS), initial_value="1x")
            self.readout = gui.add_markdown(self._readout_text())
            self.labels_on = gui.add_checkbox("seam labels", True)
            sources = "\n\n".join(f"**{r.name}**: {r.trace_source}" for r in st.robots)
            gui.add_markdown(sources)
        self.time_slider.on_update(lambda _: self._on_time())
        self.play_button.on_click(lambda _: self._on_play())
        self.labels_on.on_update(lambda _: self._show_labels(bool(self.labels_on.value)))
        back.on_click(lambda _: self._step(-1))
        fwd.on_click(lambda _: self._step(1))
        self.speed.on_update(lambda _: self.clock.set_speed(float(self.speed.value.rstrip("x"))))
        with tabs.add_tab("Teaching point"):
            pose_here = gui.add_button("pose the robot at this point")
            go_seam = gui.add_button("go to this seam in the trace")
            self.point_panel = gui.add_markdown("Click a teaching point (the small axes on the seams).")
        pose_here.on_click(lambda _: self.pose_at_point())
        go_seam.on_click(lambda _: self.go_to_seam())
        with tabs.add_tab("Jog"):
            self._jog_gui()
        with tabs.add_tab("Edit"):
            self._edit_gui()
        with tabs.add_tab("GA"):
            self._ga_gui()
        with tabs.add_tab("Messages"):
            self.messages = gui.add_markdown(panel.messages_markdown(st.warnings))

    def _jog_gui(self) -> None:
        gui = self.server.gui
        names = [r.name for r in self.state.robots]
        self.jog_robot = gui.add_dropdown("robot", tuple(names), initial_value=names[0])
        self.jog_frame = gui.add_dropdown("frame", FRAMES, initial_value="world")
        self.jog_step = gui.add_dropdown("step (deg or mm)", tuple(f"{s:g}" for s in JOG_STEPS), initial_value="1")
        self.gizmo_on = gui.add_checkbox("TCP gizmo", False)
        self.jog_readout = gui.add_markdown("")
        self.joint_sliders: dict[str, list[Any]] = {}
        self.jog_folders = {}
        for r in self.state.robots:
            jg = self.joggers[r.name]
            folder = gui.add_folder(f"{r.name} joints", visible=r.name == names[0])
            self.jog_folders[r.name] = folder
            sliders = []
            with folder:
                for j, (n, u) in enumerate(zip(jg.names, jg.units)):
                    lo, hi = float(r.solver.lower[j]), float(r.solver.upper[j])
                    s = gui.add_slider(f"{n} ({u})", lo, hi, 0.01, float(np.clip(jg.q[j], lo, hi)))
                    s.on_update(lambda _e, rn=r.name, jj=j: self._on_joint_slider(rn, jj))
                    minus, plus = gui.add_button(f"{n} -"), gui.add_button(f"{n} +")
                    minus.on_hold(lambda _e, rn=r.name, jj=j: self._joint_jog(rn, jj, -1.0), callback_hz=10.0)
                    plus.on_hold(lambda _e, rn=r.name, jj=j: self._joint_jog(rn, jj, 1.0), callback_hz=10.0)
                    sliders.append(s)
            self.joint_sliders[r.name] = sliders
        with gui.add_folder("coordinate jog"):
            for k, axis in enumerate(("X", "Y", "Z", "RX", "RY", "RZ")):
                for sign in (-1.0, 1.0):
                    b = gui.add_button(f"{axis}{'-' if sign < 0 else '+'}")
                    b.on_hold(lambda _e, kk=k, sg=sign: self._cartesian_jog(kk, sg), callback_hz=10.0)
        self.jog_robot.on_update(lambda _: self._on_jog_robot())
        self.jog_frame.on_update(lambda _: self._on_jog_frame())
        self.gizmo_on.on_update(lambda _: self._place_gizmo())
        self.gizmo = None
        self._update_jog_readout(self.joggers[names[0]].set_joint(0, self.joggers[names[0]].q[0]))

    def _edit_gui(self) -> None:
        from olp_studio.edit import SeamEditor

        gui = self.server.gui
        self.editor = SeamEditor(self.state)
        self.edit_target = gui.add_markdown("Select a teaching point (click it) to edit it.")
        limits = {"mm": 500.0, "deg": 90.0}
        self.edit_inputs = {}
        for field, label in (("dx_mm", "dx (mm)"), ("dy_mm", "dy (mm)"), ("dz_mm", "dz (mm)"),
                             ("work_deg", "work (deg)"), ("travel_deg", "travel (deg)"), ("roll_deg", "roll (deg)")):
            lim = 180.0 if field == "roll_deg" else limits[field.rsplit("_", 1)[1]]
            self.edit_inputs[field] = gui.add_number(label, 0.0, min=-lim, max=lim, step=0.1)
        self.edit_whole = gui.add_checkbox("every weld point of the seam", False)
        self.edit_note = gui.add_text("note", "")
        preview, recheck = gui.add_button("Preview"), gui.add_button("Re-check seam")
        self.edit_force = gui.add_checkbox("save even if not ok", False)
        save = gui.add_button("Save to overrides")
        self.edit_result = gui.add_markdown("")
        preview.on_click(lambda _: self.edit_preview())
        recheck.on_click(lambda _: self.edit_recheck())
        save.on_click(lambda _: self.edit_save())
        self.preview_node = None

    def current_edit(self) -> dict:
        """The edit the Edit tab describes, of the selected teaching point."""
        from olp_core.errors import UserInputError

        from olp_studio.edit import seam_edit

        if self.selected_point is None:
            raise UserInputError("select a teaching point first (click it)")
        values = {k: float(h.value) for k, h in self.edit_inputs.items()}
        return seam_edit(self.selected_point, values, whole_seam=bool(self.edit_whole.value),
                         note=str(self.edit_note.value).strip())

    def _edit_error(self, exc: Exception) -> None:
        self.edit_result.content = f"**not done**: {exc}"

    def edit_preview(self) -> None:
        """Draw the edited seam's points (orange) beside the run's."""
        from olp_core.errors import OlpError
        from olp_core.simulate import pose_of_point

        try:
            seam = self.editor.preview(self.current_edit())
        except OlpError as exc:
            return self._edit_error(exc)
        poses = np.array([pose_of_point(tp) for tp in [seam.approach, *seam.points, seam.retreat]])
        if self.preview_node is not None:
            self.preview_node.remove()
        self.preview_node = self.server.scene.add_batched_axes(
            "/edit/preview", np.array([_wxyz(t) for t in poses]), poses[:, :3, 3] / 1000.0,
            axes_length=POINT_AXES_M * 1.5, axes_radius=POINT_AXES_M / 8.0)
        self.edit_result.content = "**preview**: the edited points are drawn larger; re-check before saving"

    def edit_recheck(self) -> None:
        """Re-verify the selected point's seam with the edit (takes a second or more)."""
        from olp_core.errors import OlpError

        try:
            edit = self.current_edit()
            self.edit_result.content = f"re-checking {edit['seam']} …"
            r = self.editor.recheck(edit)
        except OlpError as exc:
            return self._edit_error(exc)
        self.edit_result.content = (f"**re-check**: {'ok' if r.ok else 'NOT ok'} ({r.seconds:.2f} s)\n\n"
                                    + "\n\n".join(line.strip() for line in r.lines))

    def edit_save(self) -> None:
        """Merge the edit into the job's overrides file (after an ok re-check, or forced)."""
        from olp_core.errors import OlpError

        try:
            path = self.editor.save(self.current_edit(), force=bool(self.edit_force.value))
        except OlpError as exc:
            return self._edit_error(exc)
        self.edit_result.content = f"**saved** to {path}: the next `olp run` of the job applies it"

    def _ga_gui(self) -> None:
        gui, st = self.server.gui, self.state
        if st.convergence:
            best = np.asarray(st.convergence["best"], float)
            x = np.arange(1, len(best) + 1, dtype=float)
            data = [x, best]
            series = [{"label": "generation"}, {"label": f"best ({st.convergence_unit})", "stroke": "#d33", "width": 2}]
            if "mean" in st.convergence and len(st.convergence["mean"]) == len(best):
                data.append(np.asarray(st.convergence["mean"], float))
                series.append({"label": f"mean ({st.convergence_unit})", "stroke": "#36c", "width": 1})
            gui.add_uplot(tuple(data), tuple(series), title="GA convergence", aspect=1.4)
            gui.add_markdown(f"{len(best)} generations: best {best[0]:.3f} → {best[-1]:.3f} {st.convergence_unit}")
        elif st.convergence_png is not None:
            from PIL import Image

            gui.add_image(np.asarray(Image.open(st.convergence_png).convert("RGB")), label="GA convergence")
        else:
            gui.add_markdown("The sequencer saved no convergence history.")

    # ------------------------------------------------------------------ playback
    def _readout_text(self) -> str:
        cycles = ", ".join(f"{r.name} {r.cycle_time_s:.2f} s" for r in self.state.robots if r.cycle_time_s is not None)
        k = self.clock.index
        doing = ", ".join(f"{r.name} {r.activity_at(k)}" for r in self.state.robots)
        return f"**time**: {self.clock.readout()}\n\n**now**: {doing}\n\n**cycle time**: {cycles or 'not known'}"

    def show_sample(self, k: int, *, full: bool = True) -> None:
        """Every robot at trace sample ``k``. ``full``: also the TCP frames, the joint sliders
        and the joggers (which start from there); playback sends the robots' joints only."""
        with self.lock:
            for name, node in self.nodes.items():
                node.show_urdf_deg(node.view.urdf_deg_at(k), tcp=full)
                if full:
                    self.joggers[name].q = node.view.controller_at(k)
            if full:
                self._sync_sliders()
            self.readout.content = self._readout_text()

    def _on_time(self) -> None:
        if self._syncing:
            return
        with self.lock:
            self.clock.pause()
            self.play_button.label = "Play"
            k = self.clock.seek(float(self.time_slider.value))
        self.show_sample(k)

    def _on_play(self) -> None:
        with self.lock:
            playing = self.clock.toggle()
            self.play_button.label = "Pause" if playing else "Play"
        if not playing:
            self.show_sample(self.clock.index)

    def _show_labels(self, on: bool) -> None:
        for h in self.scene_nodes.labels:
            h.visible = on

    def _step(self, n: int) -> None:
        with self.lock:
            k = self.clock.step(n)
            self.play_button.label = "Play"
            self._set_time_slider()
        self.show_sample(k)

    def _set_time_slider(self) -> None:
        self._syncing = True
        try:
            self.time_slider.value = round(self.clock.t_s, 3)
        finally:
            self._syncing = False

    def _play_loop(self) -> None:
        """Advance the clock every 16 ms of wall time (the wait shortened by the time the last
        frame took) while playing and show the sample it reaches (a slow frame skips samples:
        playback keeps true time). When playback stops,
        the last sample is shown in full (TCP frames, sliders, joggers)."""
        last = time.perf_counter()
        shown = -1
        while not self._stop.wait(max(0.0, self.clock.dt_s - (time.perf_counter() - last))):
            now = time.perf_counter()
            with self.lock:
                was = self.clock.playing
                k = self.clock.tick(now - last)
                playing = self.clock.playing
            last = now
            if playing and k != shown:
                with self.server.atomic():
                    self.show_sample(k, full=False)
                    self._set_time_slider()
                shown = k
                self.frames_shown += 1
            elif was and not playing:  # reached the end
                self.play_button.label = "Play"
                self.show_sample(k)
                self._set_time_slider()
                shown = -1

    # ------------------------------------------------------------------ teaching points
    def _on_point_click(self, event) -> None:
        i = event.instance_index
        if i is None or not 0 <= i < len(self.points):
            return
        self.select_point(i)

    def select_point(self, i: int) -> TeachPoint:
        """Show the panel of teaching point ``i`` (its index in :attr:`points`)."""
        p = self.points[i]
        self.selected_point = p
        self.point_panel.content = panel.point_markdown(p)
        what = (f"weld point {p.index} of {p.seam}" if p.index is not None
                else f"{p.name} of {p.seam} (follows its {'start' if p.name == 'approach' else 'end'})")
        self.edit_target.content = f"**editing**: {p.key} ({what})"
        return p

    def pose_at_point(self) -> bool:
        """Put the selected point's robot at the point's joint values (pauses playback; the
        jog continues from there). False when no point is selected or it has no IK solution."""
        p = self.selected_point
        if p is None or p.joints is None or p.robot not in self.joggers:
            return False
        with self.lock:
            jg = self.joggers[p.robot]
            jg.q = np.asarray(p.joints, float).copy()
            self.jog_robot.value = p.robot
            self._after_jog(p.robot, jg.set_joint(0, jg.q[0]))
        return True

    def go_to_seam(self) -> int | None:
        """Scrub playback to the first sample of the selected point's seam (paused); the
        sample, or None when the trace names no seams (a controller's trace)."""
        p = self.selected_point
        if p is None or p.robot is None:
            return None
        k = self.state.robot(p.robot).first_sample_of(p.seam)
        if k is None:
            self.point_panel.content = (panel.point_markdown(p) + "\n\n*the trace played names no seams "
                                        "(a controller's trace): scrub by time*")
            return None
        with self.lock:
            self.clock.pause()
            self.play_button.label = "Play"
            self.clock.seek_index(k)
            self._set_time_slider()
        self.show_sample(k)
        return k

    # ------------------------------------------------------------------ jog
    def _robot(self) -> str:
        return str(self.jog_robot.value)

    def _on_jog_robot(self) -> None:
        for name, folder in self.jog_folders.items():
            folder.visible = name == self._robot()
        self._on_jog_frame()

    def _on_jog_frame(self) -> None:
        """The readout in the new frame (or of the new robot), the gizmo's axes turned to it."""
        with self.lock:
            jg = self.joggers[self._robot()]
            self._update_jog_readout(jg.set_joint(0, jg.q[0]))
        self._place_gizmo()

    def _sync_sliders(self) -> None:
        self._syncing = True
        try:
            for name, sliders in self.joint_sliders.items():
                for s, v in zip(sliders, self.joggers[name].q):
                    s.value = float(np.clip(v, s.min, s.max))
        finally:
            self._syncing = False

    def _after_jog(self, name: str, result) -> None:
        self.clock.pause()
        self.play_button.label = "Play"
        node = self.nodes[name]
        node.show_urdf_deg(node.view.solver.kin.to_urdf(result.q))
        self._sync_sliders()
        self._update_jog_readout(result)
        if self.gizmo is not None and name == self._robot():
            self._place_gizmo()

    def _update_jog_readout(self, result) -> None:
        name = self._robot()
        jg = self.joggers[name]
        frame = str(self.jog_frame.value)
        self.jog_readout.content = panel.jog_markdown(name, jg.names, jg.units, result, jg.tcp_world(), frame,
                                                      jg.tcp_in(frame))

    def _on_joint_slider(self, name: str, j: int) -> None:
        if self._syncing:
            return
        with self.lock:
            r = self.joggers[name].set_joint(j, float(self.joint_sliders[name][j].value))
            self._after_jog(name, r)

    def _joint_jog(self, name: str, j: int, sign: float) -> None:
        with self.lock:
            r = self.joggers[name].joint_jog(j, sign * float(self.jog_step.value))
            self._after_jog(name, r)

    def _cartesian_jog(self, k: int, sign: float) -> None:
        with self.lock:
            name, step = self._robot(), sign * float(self.jog_step.value)
            d, rot = np.zeros(3), np.zeros(3)
            (d if k < 3 else rot)[k % 3] = step
            r = self.joggers[name].cartesian_jog(str(self.jog_frame.value), d, rot)
            self._after_jog(name, r)

    def _place_gizmo(self) -> None:
        """The TCP gizmo of the jog robot, its axes those of the jog frame."""
        with self.lock:
            if not self.gizmo_on.value:
                if self.gizmo is not None:
                    self.gizmo.remove()
                    self.gizmo = None
                return
            jg = self.joggers[self._robot()]
            t = jg.tcp_world()
            g = np.eye(4)
            g[:3, :3] = jg.frame_world(str(self.jog_frame.value))[:3, :3]
            g[:3, 3] = t[:3, 3]
            self._gizmo_offset = np.linalg.inv(g) @ t
            if self.gizmo is None:
                self.gizmo = self.server.scene.add_transform_controls("/gizmo", scale=0.25, wxyz=_wxyz(g),
                                                                      position=g[:3, 3] / 1000.0)
                self.gizmo.on_update(lambda _: self._on_gizmo())
            else:
                self._syncing = True
                try:
                    self.gizmo.wxyz, self.gizmo.position = _wxyz(g), g[:3, 3] / 1000.0
                finally:
                    self._syncing = False

    def _on_gizmo(self) -> None:
        if self._syncing or self.gizmo is None:
            return
        with self.lock:
            name = self._robot()
            target = _matrix(self.gizmo.wxyz, self.gizmo.position) @ self._gizmo_offset
            r = self.joggers[name].move_to(target)
            self._after_jog(name, r)
            if not r.ok:
                self._place_gizmo()  # back to where the TCP is


def export_html(state: "StudioState", *, max_frames: int = 2000, host: str = "127.0.0.1") -> tuple[str, int]:
    """The standalone HTML replay of ``state``: the scene and the trace, every ``stride``-th
    sample (so at most ``max_frames`` frames) played at true time. Returns (html, frames)."""
    import socket

    import viser

    with socket.socket() as s:  # a free local port for the recording server (no client connects)
        s.bind((host, 0))
        port = s.getsockname()[1]
    server = viser.ViserServer(host=host, port=port, verbose=False)
    try:
        points = teaching_points(state, solve=False)
        nodes = build_scene(server, state, points).robots
        stride = max(1, -(-state.samples // max_frames))
        frames = list(range(0, state.samples, stride)) or [0]
        if frames[-1] != max(state.samples - 1, 0):
            frames.append(max(state.samples - 1, 0))
        for node in nodes.values():
            node.show_urdf_deg(node.view.urdf_deg_at(0))
        ser = server.get_scene_serializer()
        prev = 0
        for k in frames:
            ser.insert_sleep((k - prev) * state.dt_s)
            prev = k
            for node in nodes.values():
                if node.view.samples:
                    node.show_urdf_deg(node.view.urdf_deg_at(k))
            server.flush()
        return ser.as_html(), len(frames)
    finally:
        server.stop()
