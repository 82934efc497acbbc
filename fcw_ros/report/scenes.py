# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Viewer-ready rosbag2 (MCAP) bags of chosen cases: Foxglove or RViz play the accident.

Per animation step (sim time, ``frame_step_s`` apart) the bag holds:

- ``/clock`` (``rosgraph_msgs/msg/Clock``): the sim time;
- ``/fcw/scene/markers`` (``visualization_msgs/msg/MarkerArray``): car boxes (original, with
  FCW), cyclist box, sensor cone with its range, line of sight, occluders, paths, a label;
- ``/fcw/scene/car_pose``, ``/fcw/scene/car_pose_with_fcw``, ``/fcw/scene/cyclist_pose``
  (``geometry_msgs/msg/PoseStamped``): the original car, the car with the FCW braking, the
  cyclist;
- ``/fcw/scene/info`` (``std_msgs/msg/String``): JSON with the case, the combination and the
  outcome, once per case.

Occluders and paths are sent with the first step of a case and then every
:data:`STATIC_EVERY` steps. Everything is in frame ``map`` (x east, y north, z up: the world
frame of the case). Several cases play one after the other, each in its own time segment; a
``DELETEALL`` marker clears the scene between them. Every number comes from
:mod:`fcw_ros.report.playback` (and so from :mod:`fcw_ros.core`). Written with rosbags (MCAP
storage, typestore ``ROS2_JAZZY``), so no ROS installation is needed.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
import itertools
import json
import math
from pathlib import Path
import shutil
from typing import Any

import numpy as np
import shapely

from fcw_ros.core.case import Case
from fcw_ros.core.errors import FcwError
from fcw_ros.core.params import ParamGrid
from fcw_ros.report import style
from fcw_ros.report.playback import (
    frame_times,
    outcome_text,
    scene_state,
    SceneState,
    simulate_in_grid,
    Simulation,
)

FRAME = 'map'
CLOCK_TOPIC = '/clock'
MARKERS_TOPIC = '/fcw/scene/markers'
CAR_POSE_TOPIC = '/fcw/scene/car_pose'
CAR_CF_POSE_TOPIC = '/fcw/scene/car_pose_with_fcw'
CYCLIST_POSE_TOPIC = '/fcw/scene/cyclist_pose'
INFO_TOPIC = '/fcw/scene/info'
TOPICS = {
    CLOCK_TOPIC: 'rosgraph_msgs/msg/Clock',
    MARKERS_TOPIC: 'visualization_msgs/msg/MarkerArray',
    CAR_POSE_TOPIC: 'geometry_msgs/msg/PoseStamped',
    CAR_CF_POSE_TOPIC: 'geometry_msgs/msg/PoseStamped',
    CYCLIST_POSE_TOPIC: 'geometry_msgs/msg/PoseStamped',
    INFO_TOPIC: 'std_msgs/msg/String',
}
#: Marker namespaces.
NS_CAR, NS_CAR_CF, NS_CYCLIST = 'car_original', 'car_with_fcw', 'cyclist'
NS_CONE, NS_CONE_EDGE, NS_SIGHT = 'sensor_cone', 'sensor_cone_edge', 'line_of_sight'
NS_OCCLUDERS, NS_OCCLUDER_EDGES, NS_PATHS, NS_LABEL = ('occluders', 'occluder_edges', 'paths',
                                                       'label')
CAR_HEIGHT, CYCLIST_HEIGHT, OCCLUDER_HEIGHT = 1.5, 1.7, 0.02
CONE_SEGMENTS = 32
#: Sim time of the first message (1 s: viewers show small times as a 1970 date).
START_TIME_NS = 1_000_000_000
#: Pause between two cases (s).
CASE_GAP_S = 1.0
FRAME_STEP_S = 0.05
#: The static markers (occluders, paths) are repeated every this many steps (they persist in
#: the viewers; the repetition keeps them after a seek).
STATIC_EVERY = 20


class SceneBagError(FcwError):
    """A scene bag cannot be written (path exists, nothing to write)."""


@dataclass
class SceneBag:
    """What :func:`write_scene_bag` wrote.

    :param path: the rosbag2 directory (``metadata.yaml`` and one ``.mcap`` file)
    :param case_ids: the cases, in play order
    :param segments: (case id, first and last sim time in ns) of every case
    :param n_messages: messages per topic
    """

    path: Path
    case_ids: list[str] = field(default_factory=list)
    segments: list[tuple[str, int, int]] = field(default_factory=list)
    n_messages: dict[str, int] = field(default_factory=dict)

    @property
    def mcap_files(self) -> list[Path]:
        return sorted(self.path.glob('*.mcap'))


def _typestore() -> Any:
    from rosbags.typesys import get_typestore, Stores  # noqa: PLC0415 (loaded on use)
    return get_typestore(Stores.ROS2_JAZZY)


class _Messages:
    """Builders of the ROS 2 messages of a scene, on the rosbags typestore."""

    def __init__(self, typestore: Any):
        self.ts = typestore
        types = typestore.types
        self.Time = types['builtin_interfaces/msg/Time']
        self.Duration = types['builtin_interfaces/msg/Duration']
        self.Header = types['std_msgs/msg/Header']
        self.ColorRGBA = types['std_msgs/msg/ColorRGBA']
        self.String = types['std_msgs/msg/String']
        self.Point = types['geometry_msgs/msg/Point']
        self.Quaternion = types['geometry_msgs/msg/Quaternion']
        self.Pose = types['geometry_msgs/msg/Pose']
        self.PoseStamped = types['geometry_msgs/msg/PoseStamped']
        self.Vector3 = types['geometry_msgs/msg/Vector3']
        self.Marker = types['visualization_msgs/msg/Marker']
        self.MarkerArray = types['visualization_msgs/msg/MarkerArray']
        self.MeshFile = types['visualization_msgs/msg/MeshFile']
        self.CompressedImage = types['sensor_msgs/msg/CompressedImage']
        self.Clock = types['rosgraph_msgs/msg/Clock']

    def time(self, stamp_ns: int) -> Any:
        return self.Time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000)

    def header(self, stamp_ns: int) -> Any:
        return self.Header(stamp=self.time(stamp_ns), frame_id=FRAME)

    def pose(self, x: float, y: float, z: float, yaw: float) -> Any:
        return self.Pose(position=self.Point(x=float(x), y=float(y), z=float(z)),
                         orientation=self.Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw),
                                                     w=math.cos(0.5 * yaw)))

    def pose_stamped(self, stamp_ns: int, x: float, y: float, yaw: float) -> Any:
        return self.PoseStamped(header=self.header(stamp_ns), pose=self.pose(x, y, 0.0, yaw))

    def colour(self, hex_colour: str, alpha: float = 1.0) -> Any:
        r, g, b = style.hex_to_rgb(hex_colour)
        return self.ColorRGBA(r=r / 255.0, g=g / 255.0, b=b / 255.0, a=float(alpha))

    def marker(self, stamp_ns: int, ns: str, marker_id: int, marker_type: int, *,
               pose: Any | None = None, scale: tuple[float, float, float] = (1.0, 1.0, 1.0),
               colour: Any | None = None, points: Sequence[tuple[float, float, float]] = (),
               text: str = '', action: int | None = None) -> Any:
        marker_cls = self.Marker
        return marker_cls(
            header=self.header(stamp_ns), ns=ns, id=marker_id, type=marker_type,
            action=marker_cls.ADD if action is None else action,
            pose=pose if pose is not None else self.pose(0.0, 0.0, 0.0, 0.0),
            scale=self.Vector3(x=float(scale[0]), y=float(scale[1]), z=float(scale[2])),
            color=colour if colour is not None else self.colour('#FFFFFF'),
            lifetime=self.Duration(sec=0, nanosec=0), frame_locked=False,
            points=[self.Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points],
            colors=[], texture_resource='',
            texture=self.CompressedImage(header=self.header(stamp_ns), format='',
                                         data=np.zeros(0, dtype=np.uint8)),
            uv_coordinates=[], text=text, mesh_resource='',
            mesh_file=self.MeshFile(filename='', data=np.zeros(0, dtype=np.uint8)),
            mesh_use_embedded_materials=False)


def _cone_triangles(state: SceneState, fov_deg: float, range_m: float
                    ) -> tuple[list[tuple[float, float, float]], list[tuple[float, float, float]]]:
    """Triangle fan (filled cone) and its outline, at z = 0.03."""
    half = math.radians(fov_deg)
    angles = np.linspace(state.car_yaw - half, state.car_yaw + half, CONE_SEGMENTS + 1)
    rim = [(state.sensor_x + range_m * math.cos(a), state.sensor_y + range_m * math.sin(a), 0.03)
           for a in angles]
    apex = (state.sensor_x, state.sensor_y, 0.03)
    triangles = []
    for a, b in itertools.pairwise(rim):
        triangles += [apex, a, b]
    return triangles, [apex, *rim, apex]


def _polygon_triangles(polygon: np.ndarray, z: float) -> list[tuple[float, float, float]]:
    """Triangles covering a (possibly non-convex) occluder footprint."""
    shape = shapely.Polygon(polygon)
    triangles = shapely.constrained_delaunay_triangles(shape)
    points: list[tuple[float, float, float]] = []
    for triangle in shapely.get_parts(triangles):
        coords = np.asarray(triangle.exterior.coords)[:3]
        points += [(float(x), float(y), z) for x, y in coords]
    return points


def _scene_markers(msgs: _Messages, sim: Simulation, t: float, stamp_ns: int, *,
                   static: bool = True) -> tuple[list[Any], SceneState, SceneState]:
    """The markers of one step; ``static`` adds the occluders and paths."""
    case = sim.case
    marker_cls = msgs.Marker
    original = scene_state(sim, t, counterfactual=False)
    with_fcw = scene_state(sim, t, counterfactual=True)
    markers = [
        msgs.marker(stamp_ns, NS_CAR, 0, marker_cls.CUBE,
                    pose=msgs.pose(original.car_x, original.car_y, 0.5 * CAR_HEIGHT,
                                   original.car_yaw),
                    scale=(case.car.length, case.car.width, CAR_HEIGHT),
                    colour=msgs.colour(style.CAR_COLOUR, 0.45)),
        msgs.marker(stamp_ns, NS_CAR_CF, 0, marker_cls.CUBE,
                    pose=msgs.pose(with_fcw.car_x, with_fcw.car_y, 0.5 * CAR_HEIGHT,
                                   with_fcw.car_yaw),
                    scale=(case.car.length, case.car.width, CAR_HEIGHT),
                    colour=msgs.colour(style.CAR_CF_COLOUR, 0.9)),
        msgs.marker(stamp_ns, NS_CYCLIST, 0, marker_cls.CUBE,
                    pose=msgs.pose(original.cyc_x, original.cyc_y, 0.5 * CYCLIST_HEIGHT,
                                   original.cyc_yaw),
                    scale=(case.cyclist.length, case.cyclist.width, CYCLIST_HEIGHT),
                    colour=msgs.colour(style.CYCLIST_COLOUR, 0.95)),
    ]
    # The sensor of the method looks from the original car (SPEC 2).
    fill, edge = _cone_triangles(original, sim.sensor.fov_deg, sim.sensor.range_m)
    markers.append(msgs.marker(stamp_ns, NS_CONE, 0, marker_cls.TRIANGLE_LIST, points=fill,
                               colour=msgs.colour(style.CONE_COLOUR, 0.3)))
    markers.append(msgs.marker(stamp_ns, NS_CONE_EDGE, 0, marker_cls.LINE_STRIP, points=edge,
                               scale=(0.08, 0.0, 0.0), colour=msgs.colour('#C9A227', 0.9)))
    sight_colour = (style.SIGHT_BLOCKED_COLOUR if original.occluded
                    else style.SIGHT_VISIBLE_COLOUR)
    markers.append(msgs.marker(
        stamp_ns, NS_SIGHT, 0, marker_cls.LINE_LIST,
        points=[(original.sensor_x, original.sensor_y, 1.0), (original.cyc_x, original.cyc_y,
                                                              1.0)],
        scale=(0.15 if original.detected else 0.06, 0.0, 0.0),
        colour=msgs.colour(sight_colour, 1.0)))
    for i, occluder in enumerate(case.occluders if static else ()):
        markers.append(msgs.marker(stamp_ns, NS_OCCLUDERS, i, marker_cls.TRIANGLE_LIST,
                                   points=_polygon_triangles(occluder.polygon, OCCLUDER_HEIGHT),
                                   colour=msgs.colour(style.OCCLUDER_COLOUR, 0.9)))
        ring = [(float(x), float(y), OCCLUDER_HEIGHT) for x, y in occluder.polygon]
        markers.append(msgs.marker(stamp_ns, NS_OCCLUDER_EDGES, i, marker_cls.LINE_STRIP,
                                   points=[*ring, ring[0]], scale=(0.06, 0.0, 0.0),
                                   colour=msgs.colour('#555555', 1.0)))
    for i, track in enumerate((case.car.track, case.cyclist.track) if static else ()):
        step = max(1, track.t.shape[0] // 100)
        points = [(float(x), float(y), 0.01)
                  for x, y in zip(track.x[::step], track.y[::step], strict=True)]
        points.append((float(track.x[-1]), float(track.y[-1]), 0.01))
        markers.append(msgs.marker(stamp_ns, NS_PATHS, i, marker_cls.LINE_STRIP, points=points,
                                   scale=(0.05, 0.0, 0.0),
                                   colour=msgs.colour(style.PATH_COLOUR, 0.9)))
    ttc = f', TTC {-t:.2f} s' if t < 0.0 else ''
    label = (f'{case.case_id} ({case.scenario})  t = {t:+.2f} s{ttc}\n'
             f'FOV {style.fmt_value(sim.sensor.fov_deg)} deg, FCW '
             f'{style.fmt_value(sim.trigger_ttc_s)} s, DR {style.fmt_value(sim.reaction_s)} s: '
             f'{outcome_text(sim)}')
    markers.append(msgs.marker(stamp_ns, NS_LABEL, 0, marker_cls.TEXT_VIEW_FACING,
                               pose=msgs.pose(original.cyc_x, original.cyc_y, 4.0, 0.0),
                               scale=(0.0, 0.0, 0.8), colour=msgs.colour('#FFFFFF', 1.0),
                               text=label))
    return markers, original, with_fcw


def _info(sim: Simulation) -> str:
    return json.dumps({
        'case_id': sim.case.case_id, 'scenario': sim.case.scenario,
        'fov_deg': sim.sensor.fov_deg, 'trigger_ttc_s': sim.trigger_ttc_s,
        'reaction_s': sim.reaction_s, 'range_m': sim.sensor.range_m,
        'decel_mps2': sim.decel_mps2, 'visibility': sim.sensor.visibility,
        'outcome': sim.outcome.outcome, 'reason': sim.outcome.reason,
        'warning_time_s': sim.warning.warning_time_s, 'brake_time_s': sim.brake.brake_time_s,
        'impact_speed_mps': sim.outcome.impact_speed_mps,
        'original_impact_speed_mps': sim.outcome.original_impact_speed_mps,
    })


def _prepare_path(path: Path, overwrite: bool) -> None:
    if not path.exists():
        return
    if not overwrite:
        raise SceneBagError(f'{path} exists (rosbags writes a new bag directory; remove it or '
                            'pass overwrite)')
    if not path.is_dir() or not (path / 'metadata.yaml').exists():
        raise SceneBagError(f'{path} exists and is not a rosbag2 directory: not replacing it')
    shutil.rmtree(path)


def write_simulations_bag(path: Path | str, simulations: Iterable[Simulation], *,
                          frame_step_s: float = FRAME_STEP_S, start_time_ns: int = START_TIME_NS,
                          overwrite: bool = False) -> SceneBag:
    """Write a viewer bag of already simulated cases (see the module doc for the topics).

    :param path: the rosbag2 directory to create
    :param simulations: from :func:`fcw_ros.report.playback.simulate`, played in this order
    :param frame_step_s: sim seconds between two steps
    :param start_time_ns: sim time of the first message
    :param overwrite: replace an existing rosbag2 directory at ``path``
    :raises SceneBagError: the path exists, or there is nothing to write
    """
    from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: PLC0415 (loaded on use)

    sims = list(simulations)
    if not sims:
        raise SceneBagError('no case to write')
    path = Path(path)
    _prepare_path(path, overwrite)
    path.parent.mkdir(parents=True, exist_ok=True)
    ts = _typestore()
    msgs = _Messages(ts)
    result = SceneBag(path)
    result.n_messages = dict.fromkeys(TOPICS, 0)
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {topic: writer.add_connection(topic, msgtype, typestore=ts)
                       for topic, msgtype in TOPICS.items()}

        def put(topic: str, stamp_ns: int, message: Any) -> None:
            writer.write(connections[topic], stamp_ns,
                         bytes(ts.serialize_cdr(message, TOPICS[topic])))
            result.n_messages[topic] += 1

        offset_ns = int(start_time_ns)
        for sim in sims:
            start, end = sim.time_span()
            times = frame_times(start, end, frame_step_s)
            first_ns = offset_ns
            put(INFO_TOPIC, first_ns, msgs.String(data=_info(sim)))
            clear = msgs.marker(first_ns, '', 0, msgs.Marker.CUBE,
                                action=msgs.Marker.DELETEALL)
            stamp_ns = first_ns
            for i, t in enumerate(times):
                stamp_ns = first_ns + round((t - start) * 1e9)
                markers, original, with_fcw = _scene_markers(
                    msgs, sim, t, stamp_ns, static=i % STATIC_EVERY == 0)
                if i == 0:
                    markers.insert(0, clear)
                put(CLOCK_TOPIC, stamp_ns, msgs.Clock(clock=msgs.time(stamp_ns)))
                put(MARKERS_TOPIC, stamp_ns, msgs.MarkerArray(markers=markers))
                put(CAR_POSE_TOPIC, stamp_ns, msgs.pose_stamped(
                    stamp_ns, original.car_x, original.car_y, original.car_yaw))
                put(CAR_CF_POSE_TOPIC, stamp_ns, msgs.pose_stamped(
                    stamp_ns, with_fcw.car_x, with_fcw.car_y, with_fcw.car_yaw))
                put(CYCLIST_POSE_TOPIC, stamp_ns, msgs.pose_stamped(
                    stamp_ns, original.cyc_x, original.cyc_y, original.cyc_yaw))
            result.case_ids.append(sim.case.case_id)
            result.segments.append((sim.case.case_id, first_ns, stamp_ns))
            offset_ns = stamp_ns + round(CASE_GAP_S * 1e9)
    return result


def write_scene_bag(path: Path | str, cases: Iterable[Case],
                    combination: tuple[float, float, float], *, grid: ParamGrid | None = None,
                    frame_step_s: float = FRAME_STEP_S, start_time_ns: int = START_TIME_NS,
                    overwrite: bool = False) -> SceneBag:
    """Write a viewer bag (rosbag2, MCAP) playing ``cases`` at one parameter combination.

    This is what ``sweep --record-scenes N`` calls with the first N cases.

    :param path: the rosbag2 directory to create (must not exist unless ``overwrite``)
    :param cases: the cases, played one after the other
    :param combination: (fov_deg, trigger_ttc_s, reaction_s)
    :param grid: source of the shared settings (range_m, mount_x, mount_y, visibility,
        decel_mps2); SPEC.md defaults if None
    :param frame_step_s: sim seconds between two steps (0.05 s: 20 Hz)
    :param start_time_ns: sim time of the first message
    :param overwrite: replace an existing rosbag2 directory at ``path``
    :raises SceneBagError: the path exists, or there is no case
    :raises ParameterError: on a bad parameter
    """
    sims = [simulate_in_grid(case, combination, grid) for case in cases]
    return write_simulations_bag(path, sims, frame_step_s=frame_step_s,
                                 start_time_ns=start_time_ns, overwrite=overwrite)
