"""The MuJoCo model of a robot, compiled from the same description and URDF as its Pinocchio model.

What the MuJoCo URDF importer needs (spec/robots.md): a `<mujoco><compiler .../></mujoco>` block and a
floating root joint inserted into the URDF text, mesh URIs resolved to files. Then: floor, lights, box soles
(the only feet contacts; robot geoms meet only the floor, never each other), position servos on every
actuated joint, force/torque sensors and an IMU. Joint maps Pinocchio <-> MuJoCo are built once, by name.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import mujoco  # sotshell/robots/sim/__init__.py has set the MUJOCO_GL default before this runs
import numpy as np
import pinocchio as pin

from sotshell.robots.description import example_robot_data_dir
from sotshell.robots.model import RobotModel
from sotshell.robots.sim.model_cache import cached_model, model_key

__all__ = ["MujocoRobot", "build_mujoco_model", "urdf_for_mujoco"]

_CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}
_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "discrete": mujoco.mjtIntegrator.mjINT_DISCRETE,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}
_LINK_RE = re.compile(r"<link\s+name=\"([^\"]*)\".*?</link>", re.S)
ROOT_JOINT = "root_joint"
SOLE_GEOM_PREFIX = "sole_"
FT_SITE_PREFIX = "ft_"
FRAME_SITE_PREFIX = "frame_"
IMU_SITE = "imu"


def _expand_reflect(text: str) -> str:
    """Replace xacro's unexpanded `${reflect*1}` by the side's sign (+1 left links, -1 right links)."""

    def fix(m: re.Match[str]) -> str:
        sign = "-1" if "right" in m.group(1) else "1"
        return m.group(0).replace("${reflect*1}", sign)

    return _LINK_RE.sub(fix, text).replace("${reflect*1}", "1")


def urdf_for_mujoco(robot: RobotModel) -> str:
    """The URDF text MuJoCo's importer can read: compiler block, floating root, absolute mesh paths."""
    d = robot.description
    text = _expand_reflect(d.mujoco_urdf.read_text())
    text = text.replace("package://example-robot-data/robots/", f"{example_robot_data_dir()}/")
    m = re.search(r"<robot\b[^>]*>", text)
    if m is None:
        raise ValueError(f"{d.mujoco_urdf}: no <robot> element")
    block = (
        f'<mujoco><compiler meshdir="{d.mujoco_urdf.parent}" discardvisual="false" fusestatic="false" '
        f'balanceinertia="true"/></mujoco>'
        f'<link name="world"/><joint name="{ROOT_JOINT}" type="floating"><parent link="world"/>'
        f'<child link="{d.root_link}"/></joint>'
    )
    return text[: m.end()] + block + text[m.end() :]


def _wxyz(rotation: np.ndarray) -> list[float]:
    x, y, z, w = pin.Quaternion(rotation).coeffs()
    return [float(w), float(x), float(y), float(z)]


def _body_frame(model: pin.Model, fid: int) -> int:
    """The BODY frame (a URDF link, hence a MuJoCo body) that carries frame `fid`."""
    f = model.frames[fid]
    if f.type == pin.FrameType.BODY:
        return fid
    if f.type in (pin.FrameType.JOINT, pin.FrameType.FIXED_JOINT):
        for i, g in enumerate(model.frames):
            if g.type == pin.FrameType.BODY and g.parentFrame == fid:
                return i
    if fid == 0:
        raise ValueError("the universe frame has no body")
    return _body_frame(model, f.parentFrame)


@dataclass
class MujocoRobot:
    """A compiled MuJoCo model and the index maps between it and the Pinocchio model."""

    robot: RobotModel
    model: mujoco.MjModel
    #: qpos[qpos_index] = q_pin (free-flyer quaternion reordered x y z w -> w x y z by the indices).
    qpos_index: np.ndarray
    #: qvel[dof_index] = v_pin (the free-flyer's linear part also changes frame: see Simulation).
    dof_index: np.ndarray
    root_qpos: int
    root_dof: int
    root_body: int
    sole_geoms: np.ndarray
    floor_geom: int
    frame_sites: dict[str, int]
    ft_sites: dict[str, int]
    ft_adr: dict[str, tuple[int, int]]
    imu_site: int
    imu_adr: dict[str, int]

    def q_to_qpos(self, q: np.ndarray, qpos: np.ndarray) -> None:
        """Write a Pinocchio configuration into MuJoCo's qpos (in place)."""
        qpos[self.qpos_index] = q

    def qpos_to_q(self, qpos: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """MuJoCo qpos -> Pinocchio configuration."""
        if out is None:
            return qpos[self.qpos_index]
        np.take(qpos, self.qpos_index, out=out)
        return out

    def body_names(self) -> list[str]:
        return [self.model.body(i).name for i in range(1, self.model.nbody)]


class _Placer:
    """Where a Pinocchio frame sits in MuJoCo: (body name, placement in the body), from the neutral pose."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, self.data, pin.neutral(robot.model))

    def __call__(
        self, frame: str, offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    ) -> tuple[str, pin.SE3]:
        m = self.robot.model
        fid = self.robot.joint_id(frame)
        bid = _body_frame(m, fid)
        local = self.data.oMf[bid].actInv(self.data.oMf[fid]) * pin.SE3(
            np.eye(3), np.array(offset, dtype=float)
        )
        return m.frames[bid].name, local


def build_mujoco_model(robot: RobotModel) -> MujocoRobot:
    """The MuJoCo model of `robot` as its description says: compiled once, then kept (model_cache.py)."""
    d = robot.description
    urdf = urdf_for_mujoco(robot)
    # (the sites are placed from the Pinocchio model's frames: its own URDF counts too when it is another file)
    pin_urdf = d.urdf.read_text() if d.urdf != d.mujoco_urdf else ""
    parts = repr((d.name, d.root_link, d.servo, d.simulator, d.contact, d.feet, d.ft_sensors, d.imu_frame,
                  d.frames, d.extra_frames, robot.actuated_joint_names, pin_urdf))
    model = cached_model(d.name, model_key(urdf, parts), lambda: _compile(robot, urdf))
    return _index(robot, model)


def _compile(robot: RobotModel, urdf: str) -> mujoco.MjModel:
    """Compile the MuJoCo model of `robot` from ``urdf`` (`urdf_for_mujoco`'s text) and its description."""
    d = robot.description
    spec = mujoco.MjSpec.from_string(urdf)
    spec.modelname = d.name
    spec.option.timestep = d.simulator.timestep
    spec.option.integrator = _INTEGRATORS[d.simulator.integrator]
    spec.option.cone = _CONES[d.contact.cone]
    spec.option.impratio = d.contact.impratio
    spec.option.noslip_iterations = d.contact.noslip_iterations
    spec.visual.global_.offwidth = 1920
    spec.visual.global_.offheight = 1080

    # Robot geoms: visuals (contype 0) stay for pictures. Collision geoms only ever meet the floor (contype 1,
    # conaffinity 0: no self-collisions). With only_soles, the foot links' own geoms (which the sole boxes
    # replace) are dropped, and the others too unless fall_contacts keeps them for a fallen robot to lie on.
    place = _Placer(robot)
    foot_links = set()
    for f in (d.feet.left, d.feet.right):  # the sole frame's body and the link moved by the ankle joint
        fid = robot.joint_id(f)
        foot_links.add(place(f)[0])
        foot_links.add(place(robot.model.names[robot.model.frames[fid].parentJoint])[0])
    for g in list(spec.geoms):
        if g.contype == 0 and g.conaffinity == 0:
            continue
        on_foot = g.parent.name in foot_links
        if d.contact.only_soles and (on_foot or not d.contact.fall_contacts):
            spec.delete(g)
        elif d.contact.only_soles:  # fall contacts: plain sliding friction is enough to lie on the floor
            g.contype, g.conaffinity, g.condim, g.friction = 1, 0, 3, [d.contact.friction[0], 0.005, 0.0001]
        else:
            g.contype, g.conaffinity, g.condim, g.friction = 1, 0, d.contact.condim, list(d.contact.friction)
    used = {g.meshname for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH}
    for mesh in list(spec.meshes):
        if mesh.name not in used:
            spec.delete(mesh)

    # Box soles, bottom face on the sole frame, on a (possibly new, massless) body at the sole frame so the
    # ankle force sensors measure exactly what the floor transmits.
    half = [s / 2 for s in d.feet.sole_size]
    cx, cy = d.feet.sole_center
    # a stiffer contact impedance (robots/<name>.toml [contact] solimp), on the soles and the floor alike (MuJoCo
    # mixes the two geoms' values)
    solimp = {} if d.contact.solimp is None else {"solimp": list(d.contact.solimp)}
    for side, frame in (("left", d.feet.left), ("right", d.feet.right)):
        body = spec.body(frame)
        if body is None:
            parent_name, local = place(frame)
            body = spec.body(parent_name).add_body(
                name=frame, pos=local.translation.tolist(), quat=_wxyz(local.rotation)
            )
        body.add_geom(
            name=SOLE_GEOM_PREFIX + side,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=half,
            pos=[cx, cy, half[2]],
            contype=1,
            conaffinity=0,
            condim=d.contact.condim,
            friction=list(d.contact.friction),
            rgba=[0.25, 0.25, 0.3, 1.0],
            group=0,
            density=0.0,
            **solimp,
        )

    for alias, frame in robot.named_frames.items():
        body_name, local = place(frame)
        spec.body(body_name).add_site(
            name=FRAME_SITE_PREFIX + alias,
            pos=local.translation.tolist(),
            quat=_wxyz(local.rotation),
            group=4,
        )
    for s in d.ft_sensors:
        if spec.body(s.frame) is not None:  # the frame is a body (a link or a sole plate): on it
            body_name, local = s.frame, pin.SE3(np.eye(3), np.array(s.offset, dtype=float))
        else:
            body_name, local = place(s.frame, s.offset)
        spec.body(body_name).add_site(
            name=FT_SITE_PREFIX + s.name,
            pos=local.translation.tolist(),
            quat=_wxyz(local.rotation),
            size=[0.01, 0.01, 0.01],
            group=4,
        )
        spec.add_sensor(
            name=f"{s.name}_force",
            type=mujoco.mjtSensor.mjSENS_FORCE,
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            objname=FT_SITE_PREFIX + s.name,
        )
        spec.add_sensor(
            name=f"{s.name}_torque",
            type=mujoco.mjtSensor.mjSENS_TORQUE,
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            objname=FT_SITE_PREFIX + s.name,
        )
    body_name, local = place(d.imu_frame)
    spec.body(body_name).add_site(
        name=IMU_SITE, pos=local.translation.tolist(), quat=_wxyz(local.rotation), group=4
    )
    for kind, stype in (
        ("quat", mujoco.mjtSensor.mjSENS_FRAMEQUAT),
        ("gyro", mujoco.mjtSensor.mjSENS_GYRO),
        ("acc", mujoco.mjtSensor.mjSENS_ACCELEROMETER),
    ):
        spec.add_sensor(name=f"imu_{kind}", type=stype, objtype=mujoco.mjtObj.mjOBJ_SITE, objname=IMU_SITE)

    # Position servos in Pinocchio's joint order, so ctrl = q_pin[7:] needs no index map.
    for jname in robot.actuated_joint_names:
        joint = spec.joint(jname)
        if joint is None:
            raise ValueError(f"{d.mujoco_urdf}: joint {jname!r} of {d.urdf.name} is missing")
        joint.armature = d.servo.armature
        act = spec.add_actuator(name=jname, target=jname, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=d.servo.kp, kv=d.servo.kv)

    # Floor (the only thing robot geoms collide with), lights, a checker texture for pictures.
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.82, 0.84, 0.86],
        rgb2=[0.62, 0.65, 0.68],
        width=512,
        height=512,
    )
    spec.add_material(name="floor", textures=["", "grid"], texrepeat=[8, 8], reflectance=0.05)
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[20, 20, 0.1],
        contype=0,
        conaffinity=1,
        condim=d.contact.condim,
        friction=list(d.contact.friction),
        material="floor",
        **solimp,
    )
    spec.worldbody.add_light(
        name="sun", pos=[0, 0, 5], dir=[0, 0, -1], diffuse=[0.6, 0.6, 0.6], castshadow=False
    )
    spec.worldbody.add_light(name="key", pos=[3, -3, 4], dir=[-0.5, 0.5, -0.7], diffuse=[0.4, 0.4, 0.4])
    return spec.compile()


def _index(robot: RobotModel, model: mujoco.MjModel) -> MujocoRobot:
    root = model.joint(ROOT_JOINT)
    rq, rd = int(model.jnt_qposadr[root.id]), int(model.jnt_dofadr[root.id])
    qpos_index = np.empty(robot.nq, dtype=np.intp)
    qpos_index[:3] = rq + np.arange(3)
    qpos_index[3:7] = [rq + 4, rq + 5, rq + 6, rq + 3]  # Pinocchio x y z w <- MuJoCo w x y z
    dof_index = np.empty(robot.nv, dtype=np.intp)
    dof_index[:6] = rd + np.arange(6)
    for k, jname in enumerate(robot.actuated_joint_names):
        j = model.joint(jname).id
        qpos_index[7 + k] = model.jnt_qposadr[j]
        dof_index[6 + k] = model.jnt_dofadr[j]
    assert model.nu == robot.njoints and sorted(qpos_index) == list(range(model.nq))
    d = robot.description
    ft_adr = {}
    for s in d.ft_sensors:
        f, t = model.sensor(f"{s.name}_force"), model.sensor(f"{s.name}_torque")
        ft_adr[s.name] = (int(model.sensor_adr[f.id]), int(model.sensor_adr[t.id]))
    imu_adr = {k: int(model.sensor_adr[model.sensor(f"imu_{k}").id]) for k in ("quat", "gyro", "acc")}
    return MujocoRobot(
        robot=robot,
        model=model,
        qpos_index=qpos_index,
        dof_index=dof_index,
        root_qpos=rq,
        root_dof=rd,
        root_body=int(model.body(d.root_link).id),
        sole_geoms=np.array([model.geom(SOLE_GEOM_PREFIX + s).id for s in ("left", "right")], dtype=np.intp),
        floor_geom=int(model.geom("floor").id),
        frame_sites={a: int(model.site(FRAME_SITE_PREFIX + a).id) for a in robot.named_frames},
        ft_sites={s.name: int(model.site(FT_SITE_PREFIX + s.name).id) for s in d.ft_sensors},
        ft_adr=ft_adr,
        imu_site=int(model.site(IMU_SITE).id),
        imu_adr=imu_adr,
    )
