"""The ROS 2 bridge against an independent DDS: Eclipse Cyclone DDS (PyPI `cyclonedds`) plays the
robot and its people tracker, with ROS 2's topic and type naming (`rt/odom`,
`nav_msgs::msg::dds_::Odometry_`) and CDR encoding.

`fonav run --bridge ros2 --lockstep` runs predictor, grouper and MPC behind the bridge on S1's
aisle (default preset). Python publishes a person standing on the route 4 m ahead and the
robot's odometry; each odometry opens a tick, and the cmd_vel that comes back is integrated as
a unicycle (0.2 s) before the next. The test checks that a command comes back for every tick,
that the robot passes the person without touching them (closest centre distance above the two
radii) and gets past them along the route, and it lists the bridge's topics as Cyclone DDS
discovered them. tools/test.sh runs it with FONAV_BIN=target/debug/fonav.
"""

import json
import math
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest

cyclonedds = pytest.importorskip("cyclonedds")
from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import array, float32, float64, int32, sequence, uint8, uint32  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402
from _common import ROOT, fonav_bin  # noqa: E402

TICK_S = 0.2
TICKS = 90  # 18 s: S1's aisle start to well past the person
ROBOT_R, PERSON_R = 0.3, 0.3  # [robot] radius_m and [pedestrian] radius_m of the default preset
DOMAIN = 37  # away from a developer's ROS 2 graph on domain 0


def ros(pkg: str, name: str) -> str:
    return f"{pkg}::msg::dds_::{name}_"


@dataclass
class Time(IdlStruct, typename=ros("builtin_interfaces", "Time")):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename=ros("std_msgs", "Header")):
    stamp: Time = field(default_factory=Time)
    frame_id: str = "map"


@dataclass
class Point(IdlStruct, typename=ros("geometry_msgs", "Point")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Vector3(IdlStruct, typename=ros("geometry_msgs", "Vector3")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Quaternion(IdlStruct, typename=ros("geometry_msgs", "Quaternion")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@dataclass
class Pose(IdlStruct, typename=ros("geometry_msgs", "Pose")):
    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
class PoseWithCovariance(IdlStruct, typename=ros("geometry_msgs", "PoseWithCovariance")):
    pose: Pose = field(default_factory=Pose)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@dataclass
class Twist(IdlStruct, typename=ros("geometry_msgs", "Twist")):
    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass
class TwistWithCovariance(IdlStruct, typename=ros("geometry_msgs", "TwistWithCovariance")):
    twist: Twist = field(default_factory=Twist)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@dataclass
class Odometry(IdlStruct, typename=ros("nav_msgs", "Odometry")):
    header: Header = field(default_factory=Header)
    child_frame_id: str = "base_link"
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)


@dataclass
class Person(IdlStruct, typename=ros("people_msgs", "Person")):
    name: str = ""
    position: Point = field(default_factory=Point)
    velocity: Point = field(default_factory=Point)
    reliability: float64 = 1.0
    tagnames: sequence[str] = field(default_factory=list)
    tags: sequence[str] = field(default_factory=list)


@dataclass
class People(IdlStruct, typename=ros("people_msgs", "People")):
    header: Header = field(default_factory=Header)
    people: sequence[Person] = field(default_factory=list)


@dataclass
class PoseStamped(IdlStruct, typename=ros("geometry_msgs", "PoseStamped")):
    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)


@dataclass
class Path_(IdlStruct, typename=ros("nav_msgs", "Path")):
    header: Header = field(default_factory=Header)
    poses: sequence[PoseStamped] = field(default_factory=list)


@dataclass
class ColorRGBA(IdlStruct, typename=ros("std_msgs", "ColorRGBA")):
    r: float32 = 0.0
    g: float32 = 0.0
    b: float32 = 0.0
    a: float32 = 0.0


@dataclass
class CompressedImage(IdlStruct, typename=ros("sensor_msgs", "CompressedImage")):
    header: Header = field(default_factory=Header)
    format: str = ""
    data: sequence[uint8] = field(default_factory=list)


@dataclass
class UVCoordinate(IdlStruct, typename=ros("visualization_msgs", "UVCoordinate")):
    u: float32 = 0.0
    v: float32 = 0.0


@dataclass
class MeshFile(IdlStruct, typename=ros("visualization_msgs", "MeshFile")):
    filename: str = ""
    data: sequence[uint8] = field(default_factory=list)


@dataclass
class Marker(IdlStruct, typename=ros("visualization_msgs", "Marker")):
    header: Header = field(default_factory=Header)
    ns: str = ""
    id: int32 = 0
    type: int32 = 0
    action: int32 = 0
    pose: Pose = field(default_factory=Pose)
    scale: Vector3 = field(default_factory=Vector3)
    color: ColorRGBA = field(default_factory=ColorRGBA)
    lifetime: Time = field(default_factory=Time)
    frame_locked: bool = False
    points: sequence[Point] = field(default_factory=list)
    colors: sequence[ColorRGBA] = field(default_factory=list)
    texture_resource: str = ""
    texture: CompressedImage = field(default_factory=CompressedImage)
    uv_coordinates: sequence[UVCoordinate] = field(default_factory=list)
    text: str = ""
    mesh_resource: str = ""
    mesh_file: MeshFile = field(default_factory=MeshFile)
    mesh_use_embedded_materials: bool = False


@dataclass
class MarkerArray(IdlStruct, typename=ros("visualization_msgs", "MarkerArray")):
    markers: sequence[Marker] = field(default_factory=list)


def start_fonav(out: Path) -> tuple[subprocess.Popen, dict]:
    """Starts the bridged pipeline; returns it and the mission it drives."""
    cmd = [
        str(fonav_bin()), "run", "--bridge", "ros2", "--scenario", "s1", "--preset", "default",
        "--lockstep", "--seed", "1", "--out", str(out), "--json",
        "--set", f"ros2.domain_id={DOMAIN}",
    ]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    mission = out / "ros2-s1-lockstep-seed1" / "mission.json"
    deadline = time.time() + 120
    while not mission.exists():
        if proc.poll() is not None or time.time() > deadline:
            proc.kill()
            pytest.fail(f"fonav did not start: {proc.communicate()[1][-2000:]}")
        time.sleep(0.1)
    time.sleep(0.2)  # written in one go, but give the writer its close
    return proc, json.loads(mission.read_text())


def qos() -> Qos:
    # The bridge's QoS: reliable, keep-last 10 (ros2.reliable, ros2.history_depth).
    return Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)), Policy.History.KeepLast(10))


def along(route, s):
    """The point at arc length s along the polyline `route`."""
    for (ax, ay), (bx, by) in zip(route, route[1:]):
        seg = math.hypot(bx - ax, by - ay)
        if s <= seg:
            return ax + (bx - ax) * s / seg, ay + (by - ay) * s / seg
        s -= seg
    return route[-1]


def progress_along(route, x, y):
    """How far (x, y) lies along the route's first leg from its start, m."""
    (ax, ay), (bx, by) = route[0], route[1]
    heading = math.atan2(by - ay, bx - ax)
    return (x - ax) * math.cos(heading) + (y - ay) * math.sin(heading)


def drive(out: Path, route_in=None):
    """Plays the robot for TICKS ticks with a person standing 4 m along the mission's route;
    `route_in(route)`, if given, is published on the route topic before tick 0."""
    proc, mission = start_fonav(out)
    r = {}
    try:
        route = mission["tasks"][0]["route"]
        (x, y), (nx, ny) = route[0], route[1]
        theta = math.atan2(ny - y, nx - x)
        px, py = along(route, 4.0)
        dp = DomainParticipant(DOMAIN)
        people_w = DataWriter(dp, Topic(dp, "rt/people", People), qos=qos())
        odom_w = DataWriter(dp, Topic(dp, "rt/odom", Odometry), qos=qos())
        route_w = DataWriter(dp, Topic(dp, "rt/route", Path_), qos=qos())
        cmd_r = DataReader(dp, Topic(dp, "rt/cmd_vel", Twist), qos=qos())
        plan_r = DataReader(dp, Topic(dp, "rt/fonav/plan", Path_), qos=qos())
        markers_r = DataReader(dp, Topic(dp, "rt/fonav/predictions", MarkerArray), qos=qos())
        # The bridge's readers and its cmd_vel writer matched before tick 0: an odometry sent
        # earlier would be lost, and every odometry opens a tick.
        deadline = time.time() + 120
        while not all(
            w.get_matched_subscriptions() for w in (people_w, odom_w, route_w)
        ) or not cmd_r.get_matched_publications():
            assert proc.poll() is None, proc.communicate()[1][-2000:]
            assert time.time() < deadline, "the bridge never appeared on DDS"
            time.sleep(0.05)
        if route_in is not None:
            poses = [PoseStamped(pose=Pose(position=Point(*p))) for p in route_in(route)]
            route_w.write(Path_(poses=poses))
            time.sleep(0.1)

        commands, closest, v, w = 0, math.inf, 0.0, 0.0
        for k in range(TICKS):
            stamp = Time(sec=int(k * TICK_S), nanosec=int(round((k * TICK_S % 1) * 1e9)))
            person = Person(name="p1", position=Point(px, py))
            people_w.write(People(header=Header(stamp=stamp), people=[person]))
            time.sleep(0.03)  # people before the odometry that opens the tick
            odom = Odometry(header=Header(stamp=stamp))
            odom.pose.pose.position = Point(x, y)
            odom.pose.pose.orientation = Quaternion(z=math.sin(theta / 2), w=math.cos(theta / 2))
            odom.twist.twist = Twist(Vector3(x=v), Vector3(z=w))
            odom_w.write(odom)
            deadline = time.time() + 30
            got = cmd_r.take(N=10)
            while not got and time.time() < deadline:
                time.sleep(0.005)
                got = cmd_r.take(N=10)
            assert got, f"no cmd_vel for tick {k}"
            commands += 1
            v, w = got[-1].linear.x, got[-1].angular.z
            x += v * math.cos(theta) * TICK_S
            y += v * math.sin(theta) * TICK_S
            theta += w * TICK_S
            closest = min(closest, math.hypot(x - px, y - py))
        r["plans"], r["markers"] = plan_r.take(N=200), markers_r.take(N=200)
        r["seen"] = {
            (e.topic_name, e.type_name)
            for rd in (cmd_r, plan_r, markers_r)
            for e in map(rd.get_matched_publication_data, rd.get_matched_publications())
            if e is not None
        }
    finally:
        proc.terminate()
        out_text, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err[-2000:]
    r.update(
        counts=json.loads(out_text), commands=commands, closest=closest, person=(px, py),
        progress=progress_along(route, x, y), route=route,
    )
    return r


def test_cyclone_dds_drives_the_robot_round_a_standing_person(tmp_path):
    r = drive(tmp_path / "runs")
    print("topics published by the bridge, as Cyclone DDS saw them:")
    for t in sorted(r["seen"]):
        print("  ", *t)
    print(f"closest centre distance to the person {r['closest']:.2f} m; progress {r['progress']:.1f} m")
    assert r["commands"] == TICKS
    assert r["counts"]["fresh_commands"] == r["counts"]["ticks"] == TICKS, r["counts"]
    assert r["closest"] > ROBOT_R + PERSON_R, r["closest"]
    assert r["progress"] > 4.0 + 1.0, "the robot got past the person"
    assert ("rt/cmd_vel", ros("geometry_msgs", "Twist")) in r["seen"]
    assert ("rt/fonav/plan", ros("nav_msgs", "Path")) in r["seen"]
    assert ("rt/fonav/predictions", ros("visualization_msgs", "MarkerArray")) in r["seen"]
    # The last ticks' plan (N + 1 = 21 poses from the robot) and the ellipses round the person.
    plans, markers = r["plans"], r["markers"]
    assert plans and len(plans[-1].poses) == 21, [len(p.poses) for p in plans[-3:]]
    ellipses = [m for a in markers for m in a.markers if m.type == 3]
    assert ellipses and markers[0].markers[0].action == 3  # DELETEALL first
    px, py = r["person"]
    near = min(math.hypot(m.pose.position.x - px, m.pose.position.y - py) for m in ellipses)
    assert near < 0.5, near


def test_a_route_on_the_route_topic_replaces_the_missions(tmp_path):
    # The mission's route, cut 2 m along (short of the person): the robot stops there.
    r = drive(tmp_path / "runs", route_in=lambda route: [route[0], along(route, 2.0)])
    print(f"route cut at 2.0 m: progress {r['progress']:.2f} m, counts {r['counts']}")
    assert r["counts"]["routes"] == 1
    assert 1.5 < r["progress"] < 2.5, r["progress"]
