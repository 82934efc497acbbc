# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""A user's node in the closed loop: examples/stream_fcw as a separate process.

The example FCW knows only the topic contract of docs/stream.md. Its rule (README of the
example: constant-velocity circles, warning latched at or below ``warn_ttc_s``) is computed
here a second time, vectorised from the case data, and the node's answers are checked
against it: first with this test as the player, then in the loop of
``sweep --engine stream --external fcw``.
"""

from __future__ import annotations

from collections.abc import Iterator
import math
import os
from pathlib import Path
import subprocess
import sys
import time
from typing import Any

import numpy as np
import pytest

pytest.importorskip('rclpy')

from fcw_ros.core.case import Case
from fcw_ros.io.read import read_cases

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / 'examples' / 'stream_fcw' / 'stream_fcw.py'
SAMPLE_BAG = ROOT / 'bags' / 'sample_sweep.mcap'
WARN_TTC_S = 2.0
#: The example's default car box (its README): the test computes with the same one.
CAR_LENGTH_M, CAR_WIDTH_M = 4.5, 1.8
STEP_TIMEOUT_S = 30.0
MATCH_TIMEOUT_S = 60.0


def child_env() -> dict[str, str]:
    """This test session's ROS domain (conftest), local discovery, our tree first."""
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(ROOT), *[p for p in env.get('PYTHONPATH', '')
                                                      .split(os.pathsep) if p]])
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    return env


def start_example(*params: str) -> subprocess.Popen[str]:
    """The example node in its own process, with ``-p`` parameters."""
    args = [sys.executable, str(EXAMPLE), '--ros-args', '-p', 'use_sim_time:=true']
    for param in params:
        args += ['-p', param]
    return subprocess.Popen(args, env=child_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def stop(proc: subprocess.Popen[str]) -> str:
    """End a child (SIGINT, then SIGKILL) and return its output."""
    if proc.poll() is None:
        proc.send_signal(2)
        try:
            proc.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    out, _ = proc.communicate()
    return out or ''


@pytest.fixture(scope='module')
def sample_cases() -> list[Case]:
    return list(read_cases(SAMPLE_BAG).cases)


# --------------------------------------------------------------------------- the rule, again

def circle_ttc_series(case: Case, *, car_length_m: float = CAR_LENGTH_M,
                      car_width_m: float = CAR_WIDTH_M) -> np.ndarray:
    """The example's TTC at every sample of the case's original tracks, vectorised.

    What the player publishes before any brake: the car's centre, yaw and speed, the
    cyclist's centre and ``speed (cos yaw, sin yaw)``; both circles enclose their boxes.
    """
    car, cyc = case.car.track, case.cyclist.track
    dx, dy = cyc.x - car.x, cyc.y - car.y
    wx = cyc.speed * np.cos(cyc.yaw) - car.speed * np.cos(car.yaw)
    wy = cyc.speed * np.sin(cyc.yaw) - car.speed * np.sin(car.yaw)
    reach = 0.5 * (math.hypot(car_length_m, car_width_m)
                   + math.hypot(case.cyclist.length, case.cyclist.width))
    gap = dx * dx + dy * dy - reach * reach
    a = wx * wx + wy * wy
    b = dx * wx + dy * wy
    disc = b * b - a * gap
    approach = (a > 0.0) & (b < 0.0) & (disc >= 0.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        root = (-b - np.sqrt(np.where(approach, disc, 0.0))) / np.where(approach, a, 1.0)
    return np.where(gap <= 0.0, 0.0, np.where(approach, root, np.inf))


def test_the_rule_is_the_first_touch_of_the_circles(sample_cases: list[Case]) -> None:
    """The closed form against a brute-force search along the straight-line motion."""
    case = sample_cases[0]
    ttc = circle_ttc_series(case)
    car, cyc = case.car.track, case.cyclist.track
    reach = 0.5 * (math.hypot(CAR_LENGTH_M, CAR_WIDTH_M)
                   + math.hypot(case.cyclist.length, case.cyclist.width))
    tau = np.arange(0.0, 20.0, 1e-4)
    for k in range(0, len(case.t), 25):
        px = cyc.x[k] - car.x[k] + tau * (cyc.speed[k] * math.cos(cyc.yaw[k])
                                          - car.speed[k] * math.cos(car.yaw[k]))
        py = cyc.y[k] - car.y[k] + tau * (cyc.speed[k] * math.sin(cyc.yaw[k])
                                          - car.speed[k] * math.sin(car.yaw[k]))
        inside = np.flatnonzero(np.hypot(px, py) <= reach)
        if inside.size == 0:
            assert ttc[k] > 19.99
        else:
            assert ttc[k] == pytest.approx(tau[inside[0]], abs=2e-4)
    assert np.isfinite(ttc).any() and (ttc <= WARN_TTC_S).any()


def warning_index(ttc: np.ndarray, threshold_s: float = WARN_TTC_S) -> int | None:
    """The first sample at which the latched warning goes on, or None."""
    hits = np.flatnonzero(ttc <= threshold_s)
    return int(hits[0]) if hits.size else None


# --------------------------------------------------------------------------- this test as player

class _Player:
    """Publishes the steps of cases as the stream's player does and collects the answers."""

    def __init__(self) -> None:
        from nav_msgs.msg import Odometry
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

        from fcw_msgs.msg import FcwState, StreamObjects

        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('test_player', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=2000,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
        self.ego = self.node.create_publisher(Odometry, '/fcw/stream/ego', qos)
        self.objects = self.node.create_publisher(StreamObjects, '/fcw/stream/objects', qos)
        self.answers: list[FcwState] = []
        self.node.create_subscription(FcwState, '/fcw/stream/fcw_state', self.answers.append,
                                      qos)

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def wait_matched(self) -> None:
        deadline = time.monotonic() + MATCH_TIMEOUT_S
        while time.monotonic() < deadline:
            if (self.ego.get_subscription_count() and self.objects.get_subscription_count()
                    and self.node.count_publishers('/fcw/stream/fcw_state')):
                return
            self.executor.spin_once(timeout_sec=0.05)
        raise AssertionError('the example node never matched the stream topics')

    def step(self, case: Case, k: int, stamp_ns: int) -> None:
        """Publish step ``k`` of ``case`` (original tracks) and wait for one more answer."""
        from nav_msgs.msg import Odometry

        from fcw_msgs.msg import StreamObject, StreamObjects

        car, cyc = case.car.track, case.cyclist.track
        ego = Odometry()
        ego.header.stamp.sec, ego.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        ego.header.frame_id, ego.child_frame_id = 'map', 'base_link'
        ego.pose.pose.position.x, ego.pose.pose.position.y = float(car.x[k]), float(car.y[k])
        ego.pose.pose.orientation.z = math.sin(0.5 * car.yaw[k])
        ego.pose.pose.orientation.w = math.cos(0.5 * car.yaw[k])
        ego.twist.twist.linear.x = float(car.speed[k])
        cyclist = StreamObject(id='cyclist', type='cyclist', length=case.cyclist.length,
                               width=case.cyclist.width)
        cyclist.pose.position.x, cyclist.pose.position.y = float(cyc.x[k]), float(cyc.y[k])
        cyclist.pose.orientation.z = math.sin(0.5 * cyc.yaw[k])
        cyclist.pose.orientation.w = math.cos(0.5 * cyc.yaw[k])
        cyclist.velocity.x = float(cyc.speed[k] * math.cos(cyc.yaw[k]))
        cyclist.velocity.y = float(cyc.speed[k] * math.sin(cyc.yaw[k]))
        objects = StreamObjects(header=ego.header, case_id=case.case_id, objects=[cyclist])
        before = len(self.answers)
        self.ego.publish(ego)
        self.objects.publish(objects)
        deadline = time.monotonic() + STEP_TIMEOUT_S
        while len(self.answers) == before and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
        assert len(self.answers) == before + 1, f'no answer to step {k} of {case.case_id}'


@pytest.fixture
def player() -> Iterator[_Player]:
    player = _Player()
    try:
        yield player
    finally:
        player.close()


def test_example_answers_every_step_with_its_rule(sample_cases: list[Case],
                                                  player: _Player) -> None:
    """One FcwState per step, with the step's stamp and case id, the TTC of the rule and
    the warning latched from the rule's first step at or below the threshold; a new run
    (another case, or the same case again, as at the next grid point) starts without one."""
    cases = [c for c in sample_cases if (warning_index(circle_ttc_series(c)) or 0) > 10][:2]
    assert len(cases) == 2, 'two sample cases that warn after their first steps'
    runs = [cases[0], cases[0], cases[1]]
    node = start_example(f'warn_ttc_s:={WARN_TTC_S}')
    stride = 5  # every 5th step of each case: 100 steps a run, still the whole rule
    sent: list[tuple[int, int, int]] = []   # run, step, stamp
    try:
        player.wait_matched()
        for run, case in enumerate(runs):
            for k in range(0, len(case.t), stride):
                stamp_ns = (100 + 10 * run) * 1_000_000_000 + k * 10_000_000
                player.step(case, k, stamp_ns)
                sent.append((run, k, stamp_ns))
        time.sleep(0.2)
        player.executor.spin_once(timeout_sec=0.1)
    finally:
        output = stop(node)
    assert len(player.answers) == len(sent), output
    for run, case in enumerate(runs):
        ttc = circle_ttc_series(case)
        ks = list(range(0, len(case.t), stride))
        first = warning_index(ttc[ks])
        assert first is not None and 0 < first < len(ks) - 1, 'the run shows the latch'
        answers = [(a, k, s) for a, (r, k, s) in zip(player.answers, sent, strict=True)
                   if r == run]
        assert len(answers) == len(ks)
        for j, (answer, k, stamp_ns) in enumerate(answers):
            assert answer.case_id == case.case_id
            assert answer.header.stamp.sec * 1_000_000_000 + answer.header.stamp.nanosec == \
                stamp_ns
            assert answer.header.frame_id == 'map'
            assert answer.aeb_decel_mps2 == 0.0
            if math.isinf(ttc[k]):
                assert math.isinf(answer.ttc_s)
            else:
                assert answer.ttc_s == pytest.approx(ttc[k], rel=1e-9, abs=1e-9)
            assert answer.warning == (j >= first), (run, case.case_id, k)


# --------------------------------------------------------------------------- in the sweep's loop

REACTION_S = 0.9
#: The in-loop test's grid: two reaction times, so every case is two runs (the example must
#: start each run without a warning).
LOOP_REACTIONS_S = (0.6, 0.9)
#: The example's threshold in the loop: with the reaction above, the sample cases end
#: avoided, mitigated and with the original driver braking earlier.
LOOP_WARN_TTC_S = 1.3
#: The grid's FOV and trigger: our sensor runs with the FOV; the trigger is not the
#: example's (it uses its own threshold) and only fills its column.
FOV_DEG, TRIGGER_S = 50.0, 2.0
#: The loop runs the last seconds of each case (one closed-loop step per 10 ms of it costs
#: a DDS round trip to the example's process each).
CROP_S = 2.0
SWEEP_TIMEOUT_S = 600.0


def cropped(case: Case, seconds: float = CROP_S) -> Case:
    """The case from ``-seconds`` on (the same crash, a shorter run)."""
    from dataclasses import replace

    from fcw_ros.core.case import Agent, Track

    keep = case.t >= -seconds - 0.005

    def agent(old: Agent) -> Agent:
        track = old.track
        return replace(old, track=Track(track.t[keep], track.x[keep], track.y[keep],
                                        track.yaw[keep], track.speed[keep]))

    return replace(case, car=agent(case.car), cyclist=agent(case.cyclist))


@pytest.fixture(scope='module')
def loop_cases(sample_cases: list[Case]) -> list[Case]:
    return [cropped(case) for case in sample_cases[:4]]


def expected_records(cases: list[Case], *, warn_ttc_s: float,
                     reactions_s: tuple[float, ...] = (REACTION_S,)) -> list[Any]:
    """The outcome rows the example FCW must give in the loop, from the case data alone.

    Its warning is the first sample before t = 0 (SPEC 3: ``t_w < 0``) at which the rule's
    TTC is at or below the threshold. Until then nothing brakes, so the car is on its
    original track and the TTC is that of the original tracks. From the warning on, our
    driver model and the closed loop are SPEC 4 to 6, which the core's functions give.
    """
    from fcw_ros.core.driver import brake_command
    from fcw_ros.core.evaluate import make_record
    from fcw_ros.core.fcw import TIME_DECIMALS, Warning
    from fcw_ros.core.outcome import evaluate_brake
    from fcw_ros.core.params import DEFAULT_DECEL_MPS2

    records = []
    for case in cases:
        ttc = np.where(case.t < -0.005, circle_ttc_series(case), np.inf)
        k = warning_index(ttc, warn_ttc_s)
        if k is None:
            warning = Warning(TRIGGER_S, None, None)
        else:
            t_w = round(float(case.t[k]), TIME_DECIMALS)
            warning = Warning(TRIGGER_S, t_w, round(t_w + TRIGGER_S, TIME_DECIMALS))
        for reaction_s in reactions_s:
            brake = brake_command(case, warning, reaction_s, DEFAULT_DECEL_MPS2)
            records.append(make_record(case, FOV_DEG, warning, brake,
                                       evaluate_brake(case, brake)))
    return records


def sweep_args(cases_file: Path, out: Path, *extra: str,
               reactions_s: tuple[float, ...] = (REACTION_S,)) -> list[str]:
    return [sys.executable, '-m', 'fcw_ros.app.sweep', '--engine', 'stream', '--external', 'fcw',
            '--cases', str(cases_file), '--out', str(out), '--fov', str(FOV_DEG), '--trigger',
            str(TRIGGER_S), '--reaction', *map(str, reactions_s), '--quiet',
            '--match-timeout', '60', *extra]


def _write_cases(path: Path, cases: list[Case]) -> Path:
    from fcw_ros.io.cases import write_cases

    write_cases(path, cases)
    return path


def _outcome_lines(path: Path) -> list[str]:
    return path.read_text().splitlines()


def _expected_file(tmp_path: Path, cases: list[Case],
                   reactions_s: tuple[float, ...] = (REACTION_S,)) -> Path:
    from fcw_ros.core.results import write_outcomes_csv

    path = tmp_path / 'expected_outcomes.csv'
    write_outcomes_csv(path, expected_records(cases, warn_ttc_s=LOOP_WARN_TTC_S,
                                              reactions_s=reactions_s))
    return path


@pytest.mark.slow
def test_example_in_the_loop(loop_cases: list[Case], tmp_path: Path) -> None:
    """sweep --engine stream --external fcw with the example as a separate process writes
    the outcomes of the example's rule, byte for byte."""
    cases = loop_cases
    expected = expected_records(cases, warn_ttc_s=LOOP_WARN_TTC_S,
                                reactions_s=LOOP_REACTIONS_S)
    # the cases show the parts of the loop: a warning in each, braking that avoids or
    # mitigates, and an original brake earlier than the warned driver's
    assert {(r.outcome, r.reason) for r in expected} == {
        ('avoided', ''), ('mitigated', ''), ('no_effect', 'original_brake_earlier')}
    assert all(r.warning_time_s is not None for r in expected)
    cases_file = _write_cases(tmp_path / 'cases.jsonl', cases)
    node = start_example(f'warn_ttc_s:={LOOP_WARN_TTC_S}')
    try:
        done = subprocess.run(sweep_args(cases_file, tmp_path / 'out',
                                         reactions_s=LOOP_REACTIONS_S),
                              env=child_env(), capture_output=True, text=True,
                              timeout=SWEEP_TIMEOUT_S, check=False)
    finally:
        node_output = stop(node)
    assert done.returncode == 0, (done.stderr, node_output)
    assert (tmp_path / 'out' / 'outcomes.csv').read_bytes() == \
        _expected_file(tmp_path, cases, LOOP_REACTIONS_S).read_bytes()
    # every step of every case was answered once: the example saw no duplicates, ours none
    assert not (tmp_path / 'out' / 'errors.txt').exists() or \
        not (tmp_path / 'out' / 'errors.txt').read_text().strip()


MISBEHAVING_FCW = """
import math
import sys

import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from fcw_msgs.msg import FcwState, StreamObjects

MODE = sys.argv[1]
rclpy.init()
node = rclpy.create_node('misbehaving_fcw')
qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=2000,
                 reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
pub = node.create_publisher(FcwState, '/fcw/stream/fcw_state', qos)
first = {}


def answer(header, case_id):
    pub.publish(FcwState(header=header, case_id=case_id, warning=False, ttc_s=math.inf))


def on_objects(msg):
    if msg.case_id not in first:
        if MODE == 'foreign' and first:    # a stamp and case id of the case before
            old_id, old_header = list(first.items())[-1]
            answer(old_header, old_id)
        first[msg.case_id] = msg.header
    answer(msg.header, msg.case_id)
    if MODE == 'twice':
        answer(msg.header, msg.case_id)


node.create_subscription(StreamObjects, '/fcw/stream/objects', on_objects, qos)
try:
    rclpy.spin(node)
except KeyboardInterrupt:
    pass
"""


@pytest.mark.slow
@pytest.mark.parametrize('mode,said', [('twice', 'a second /fcw/stream/fcw_state'),
                                       ('foreign', '/fcw/stream/fcw_state with stamp')])
def test_misbehaving_answers_are_reported(mode: str, said: str, loop_cases: list[Case],
                                          tmp_path: Path) -> None:
    """An FCW that answers a step twice, or answers with the stamp and id of another case:
    the run names it, drops those answers and keeps the right ones (this FCW never warns)."""
    from fcw_ros.core.results import read_outcomes_csv

    cases = loop_cases[:3]
    script = tmp_path / 'misbehaving_fcw.py'
    script.write_text(MISBEHAVING_FCW)
    cases_file = _write_cases(tmp_path / 'cases.jsonl', cases)
    node = subprocess.Popen([sys.executable, str(script), mode], env=child_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        done = subprocess.run(sweep_args(cases_file, tmp_path / 'out'), env=child_env(),
                              capture_output=True, text=True, timeout=SWEEP_TIMEOUT_S,
                              check=False)
    finally:
        node_output = stop(node)
    assert done.returncode == 0, (done.stderr, node_output)
    assert said in done.stderr
    assert said in (tmp_path / 'out' / 'errors.txt').read_text()
    rows = read_outcomes_csv(tmp_path / 'out' / 'outcomes.csv')
    assert [(r.case_id, r.outcome, r.reason) for r in rows] == \
        [(c.case_id, 'no_effect', 'not_detected') for c in cases]


@pytest.mark.slow
def test_killed_node_then_resume(sample_cases: list[Case], tmp_path: Path) -> None:
    """The external FCW killed in the middle of a run: the sweep ends by itself with status 1,
    the cases finished before are kept, the case in play (and any run before the sweep saw
    the node gone) has its row not_evaluated with reason stalled, the others are missing;
    --resume with the node back completes them, and every row is the rule's."""
    cases = [cropped(case) for case in sample_cases[:6]]
    cases_file = _write_cases(tmp_path / 'cases.jsonl', cases)
    out = tmp_path / 'out'
    node = start_example(f'warn_ttc_s:={LOOP_WARN_TTC_S}')
    sweep = subprocess.Popen(sweep_args(cases_file, out, '--step-timeout', '2'),
                             env=child_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    try:
        deadline = time.monotonic() + SWEEP_TIMEOUT_S
        csv = out / 'outcomes.csv'
        while time.monotonic() < deadline and sweep.poll() is None:
            if csv.exists() and len(csv.read_text().splitlines()) >= 3:   # header + 2 cases
                break
            time.sleep(0.05)
        assert sweep.poll() is None, 'the sweep ended before the node could be killed'
        node.kill()
        node.wait()
        _, stderr = sweep.communicate(timeout=SWEEP_TIMEOUT_S)
    finally:
        for proc in (node, sweep):
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert sweep.returncode == 1, stderr
    assert 'stalled' in stderr
    want = _outcome_lines(_expected_file(tmp_path, cases))
    assert len(want) == len(cases) + 1
    kept = _outcome_lines(out / 'outcomes.csv')
    assert kept[0] == want[0]
    evaluated = [line for line in kept[1:] if ',not_evaluated,' not in line]
    stalled = [line for line in kept[1:] if ',not_evaluated,stalled,' in line]
    assert 2 <= len(evaluated) < len(cases) and stalled
    assert len(evaluated) + len(stalled) == len(kept) - 1
    assert set(evaluated) <= set(want[1:]), 'every evaluated row is one of the rule'
    node = start_example(f'warn_ttc_s:={LOOP_WARN_TTC_S}')
    try:
        resumed = subprocess.run(sweep_args(cases_file, out, '--resume'), env=child_env(),
                                 capture_output=True, text=True, timeout=SWEEP_TIMEOUT_S,
                                 check=False)
    finally:
        stop(node)
    assert resumed.returncode == 0, resumed.stderr
    rows = _outcome_lines(out / 'outcomes.csv')
    assert rows[0] == want[0] and sorted(rows[1:]) == sorted(want[1:])
