"""Taking a published humanoid model in as it is: packages, URDF features Drake refuses,
contact, sole frames and actuators.

What a robot config may ask of its model (see :class:`~.config.RobotConfig`):

- **Where the model is**: ``model_file`` a path, or a ``package://NAME/...`` URL resolved
  with Drake's ``PackageMap`` from ``package_paths`` (directories searched for
  ``package.xml``, or ``python:DIST``: the files of an installed Python distribution, e.g.
  ``python:example-robot-data``, whose packages are known by their package.xml name and by
  their folder's name, as the model's URLs often use it); the model's own ``package://``
  mesh URLs resolve the same way (:func:`make_package_map`, :func:`resolve_model_file`).
- **What Drake refuses** (:func:`prepare_urdf`): ``<mimic>`` on a fixed joint, joint dry
  friction, transmissions other than ``SimpleTransmission`` (their joints are actuated
  with ``actuation: all_joints``, passive otherwise) and collision meshes Drake cannot use
  for contact (only ``.obj``, ``.vtk``, ``.gltf`` are) are dropped; each is listed in
  :attr:`PreparedModel.notes`.
- **Contact** (``contact``): ``"model"`` keeps the model's collision geometry;
  ``"sole_spheres"`` drops all of it and puts a sphere of ``sole_sphere_radius`` at every
  sole corner (their lowest points at the corners), with the friction the ground is chosen
  for, so the foot-ground friction is exactly the config's ``friction``.
- **Sole corners** left empty (``sole_corners: []``) are the bottom face of the foot's
  collision box (:func:`derive_sole_corners`); with ``add_sole_frames``, **sole frames**
  the model lacks are added at their centre (:func:`AddMissingSoleFrames`).
- **Actuators** (``actuation``): ``"model"`` keeps the model's transmissions (joints left
  without one are listed as passive); ``"all_joints"`` adds an actuator to every joint with
  degrees of freedom that has none, its effort limit from ``torque_limits`` or the URDF's
  ``<limit effort>`` (:func:`AddMissingActuators`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.metadata
import os
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from loco_drake.errors import ConfigError

#: Mesh types Drake's point contact can use (convex hulls of these).
CONTACT_MESH_TYPES = (".obj", ".vtk", ".gltf")
#: ``contact`` choices.
CONTACT_MODES = ("model", "sole_spheres")
#: ``actuation`` choices.
ACTUATION_MODES = ("model", "all_joints")
#: Joint types without degrees of freedom.
FIXED_JOINTS = ("fixed",)


@dataclasses.dataclass
class PreparedModel:
    """A model ready for Drake's parser: ``text`` (URDF, to parse from a string) or None
    (parse ``path`` itself), and what was changed (``notes``, one line each)."""

    path: Path
    text: str | None
    notes: list[str]


def make_package_map(config):
    """Drake's ``PackageMap`` of ``config.package_paths``.

    Raises:
        ConfigError: a directory that does not exist, or a Python distribution that is not
            installed (naming the entry and the fix).
    """
    from pydrake.multibody.parsing import PackageMap

    package_map = PackageMap.MakeEmpty()
    for i, entry in enumerate(config.package_paths):
        name = f"{config.where}package_paths[{i}]={entry!r}"
        if entry.startswith("python:"):
            for xml in _distribution_package_xmls(entry[len("python:"):], name):
                package_map.AddPackageXml(str(xml))
                if not package_map.Contains(xml.parent.name):  # its folder's name too
                    package_map.Add(xml.parent.name, str(xml.parent))
            continue
        folder = Path(entry)
        if not folder.is_absolute():
            folder = Path(config.source_dir or ".") / folder
        if not folder.is_dir():
            raise ConfigError(f"{name}: {str(folder)!r} is not a directory")
        package_map.PopulateFromFolder(str(folder))
    return package_map


def robots_extra_installed() -> bool:
    """Whether the ``robots`` extra is installed: ``example-robot-data`` (the models of the
    bundled ``talos`` and ``g1`` configs) and ``trimesh`` (their STL visuals for Meshcat)."""
    import importlib.util

    try:
        importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return False
    return importlib.util.find_spec("trimesh") is not None


def _distribution_package_xmls(dist: str, name: str) -> list[Path]:
    try:
        distribution = importlib.metadata.distribution(dist)
    except importlib.metadata.PackageNotFoundError:
        raise ConfigError(f"{name}: the Python distribution {dist!r} is not installed "
                          f"(pip install {dist})") from None
    found = [Path(distribution.locate_file(f)) for f in distribution.files or ()
             if f.name == "package.xml"]
    if not found:
        raise ConfigError(f"{name}: the distribution {dist!r} holds no package.xml")
    return found


def model_location(config, package_map=None) -> Path:
    """Where ``config``'s model file is: ``model_file`` as a path (relative to the config's
    directory) or a ``package://`` URL resolved through ``package_map`` (default
    :func:`make_package_map`); not checked to exist.

    Raises:
        ConfigError: an empty ``model_file``, or an unknown package (with the known ones).
    """
    text = str(config.model_file)
    if not text:
        raise ConfigError(f"{config.where}model_file={text!r} must name a URDF/SDF file")
    if not text.startswith("package://"):
        path = Path(text)
        if not path.is_absolute():
            path = Path(config.source_dir or ".") / path
        return path.resolve()
    package_map = make_package_map(config) if package_map is None else package_map
    package = text[len("package://"):].split("/", 1)[0]
    if not package_map.Contains(package):
        known = sorted(package_map.GetPackageNames())
        raise ConfigError(f"{config.where}model_file={text!r}: unknown package "
                          f"{package!r}; packages of package_paths: {known} (add the "
                          "folder or python:DISTRIBUTION holding its package.xml)")
    return Path(package_map.ResolveUrl(text))


def resolve_model_file(config, package_map=None) -> Path:
    """:func:`model_location`, checked to be a file.

    Raises:
        ConfigError: as :func:`model_location`, or no such file.
    """
    path = model_location(config, package_map)
    if not path.is_file():
        state = "is not a file" if path.exists() else "does not exist"
        raise ConfigError(f"{config.where}model_file={str(config.model_file)!r}: "
                          f"{str(path)!r} {state}")
    return path


def prepare_urdf(config, path: Path, package_map=None) -> PreparedModel:
    """The URDF at ``path`` made acceptable to Drake for ``config`` (see the module): None
    as ``text`` when nothing needs changing (an SDF is parsed as it is). Visual meshes
    Drake's Meshcat cannot draw are converted (:func:`meshcat_mesh`; ``package://`` URLs
    through ``package_map``, default :func:`make_package_map`).

    Raises:
        ConfigError: the file is not XML.
    """
    if path.suffix.lower() != ".urdf":
        return PreparedModel(path, None, [])
    root = _parse_xml(config, path)
    dropped = {"mimic": [], "friction": [], "mesh": [], "transmission": []}
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        if joint.get("type") in FIXED_JOINTS and mimic is not None:
            joint.remove(mimic)
            dropped["mimic"].append(joint.get("name"))
        dynamics = joint.find("dynamics")
        if dynamics is not None and float(dynamics.get("friction", "0") or 0.0) != 0.0:
            dynamics.set("friction", "0")
            dropped["friction"].append(joint.get("name"))
    for transmission in list(root.findall("transmission")):
        kind = (transmission.findtext("type") or "").strip()
        if not kind.endswith("SimpleTransmission"):
            root.remove(transmission)
            dropped["transmission"] += [j.get("name") for j in transmission.findall("joint")]
    feet = set(config.foot_bodies)
    for link in root.iter("link"):
        for collision in list(link.findall("collision")):
            mesh = collision.find("geometry/mesh")
            if config.contact == "sole_spheres":
                link.remove(collision)
            elif mesh is not None and \
                    Path(mesh.get("filename", "")).suffix.lower() not in CONTACT_MESH_TYPES:
                link.remove(collision)
                dropped["mesh"].append(f"{link.get('name')}: "
                                       f"{Path(mesh.get('filename', '')).name}")
        if config.contact == "sole_spheres" and link.get("name") in feet:
            _add_sole_spheres(link, config)
    converted, unconverted = _convert_visual_meshes(config, root, path.parent, package_map)
    fate = "actuated directly" if config.actuation == "all_joints" else "left passive"
    notes = [f"{text} ({len(names)}): {_listing(names)}" for text, names in (
        ("<mimic> on fixed joints dropped, Drake refuses it", dropped["mimic"]),
        ("joint dry friction dropped, Drake's plant does not model it", dropped["friction"]),
        ("transmissions other than SimpleTransmission dropped (Drake takes no others), "
         + f"their joints {fate}", dropped["transmission"]),
        ("collision meshes dropped, Drake's contact takes only "
         + ", ".join(CONTACT_MESH_TYPES), dropped["mesh"]),
        (f"visual meshes converted to OBJ for Meshcat (cached in {mesh_cache_dir()})",
         converted),
        ("visual meshes Meshcat cannot draw, not converted (pip install trimesh)",
         unconverted)) if names]
    if config.contact == "sole_spheres":
        notes.append(f"contact: the model's collision geometry replaced by spheres of "
                     f"{config.sole_sphere_radius:g} m at the {len(config.sole_corners)} "
                     "sole corners of each foot")
    if not notes:
        return PreparedModel(path, None, [])
    _absolute_mesh_paths(root, path.parent)
    return PreparedModel(path, ET.tostring(root, encoding="unicode"), notes)


#: Drake's XML namespace (its URDF extensions are ``drake:...`` tags).
DRAKE_NAMESPACE = "http://drake.mit.edu"
ET.register_namespace("drake", DRAKE_NAMESPACE)


#: Mesh types Drake's Meshcat draws.
MESHCAT_MESH_TYPES = (".obj", ".gltf", ".dae")


def mesh_cache_dir() -> Path:
    """Where converted meshes are kept: ``$XDG_CACHE_HOME/loco-drake/meshes`` (default
    ``~/.cache/loco-drake/meshes``), outside any repository."""
    import os

    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "loco-drake" / "meshes"


def meshcat_mesh(source: Path) -> Path:
    """An OBJ copy of the mesh file ``source`` (e.g. STL) converted with ``trimesh``,
    cached by the SHA-256 of its bytes in :func:`mesh_cache_dir`.

    Raises:
        ImportError: ``trimesh`` is not installed.
    """
    import trimesh

    data = source.read_bytes()
    target = mesh_cache_dir() / f"{hashlib.sha256(data).hexdigest()[:20]}.obj"
    if not target.exists():
        target.parent.mkdir(parents=True, exist_ok=True)
        mesh = trimesh.load(source, file_type=source.suffix.lower()[1:], force="mesh")
        temporary = target.with_suffix(f".{os.getpid()}.tmp")
        temporary.write_text(trimesh.exchange.obj.export_obj(mesh, include_texture=False))
        os.replace(temporary, target)
    return target


def _convert_visual_meshes(config, root, folder: Path, package_map):
    """Point every visual mesh Meshcat cannot draw at its OBJ copy; returns the meshes
    converted and those that could not be (no ``trimesh``)."""
    converted, unconverted = [], []
    for visual in root.iter("visual"):
        mesh = visual.find("geometry/mesh")
        name = "" if mesh is None else mesh.get("filename", "")
        if not name or Path(name).suffix.lower() in MESHCAT_MESH_TYPES:
            continue
        if name.startswith("package://"):
            package_map = make_package_map(config) if package_map is None else package_map
            source = Path(package_map.ResolveUrl(name))
        else:
            source = Path(name) if Path(name).is_absolute() else folder / name
        try:
            mesh.set("filename", meshcat_mesh(source).as_uri())
            converted.append(Path(name).name)
        except ImportError:
            unconverted.append(Path(name).name)
    return converted, unconverted


def _listing(names: list[str], limit: int = 6) -> str:
    shown = ", ".join(repr(n) for n in names[:limit])
    return shown + (f", ... ({len(names) - limit} more)" if len(names) > limit else "")


def _parse_xml(config, path: Path):
    """The root element of the XML file ``path`` (a ``drake:`` prefix the file uses
    without declaring it is bound to Drake's namespace, as Drake's own parser reads it)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{config.where}model_file={str(path)!r} cannot be read: "
                          f"{exc}") from exc
    if "drake:" in text and "xmlns:drake" not in text:
        start = text.find("<robot")
        if start >= 0:
            text = text[:start + 6] + f' xmlns:drake="{DRAKE_NAMESPACE}"' + text[start + 6:]
    try:
        return ET.fromstring(text)
    except ET.ParseError as exc:
        raise ConfigError(f"{config.where}model_file={str(path)!r} cannot be loaded: not "
                          f"valid XML: {exc}") from exc


def _add_sole_spheres(link, config) -> None:
    """Collision spheres on ``link`` with their lowest points at the sole corners."""
    from loco_drake.robots.humanoid_urdf import ROBOT_FRICTION

    r = config.sole_sphere_radius
    for i, corner in enumerate(np.asarray(config.sole_corners, dtype=float)):
        collision = ET.SubElement(link, "collision", name=f"{link.get('name')}_sole_{i}")
        x, y, z = corner + [0.0, 0.0, r]
        ET.SubElement(collision, "origin", xyz=f"{x:.9g} {y:.9g} {z:.9g}", rpy="0 0 0")
        geometry = ET.SubElement(collision, "geometry")
        ET.SubElement(geometry, "sphere", radius=f"{r:.9g}")
        drake = "{" + DRAKE_NAMESPACE + "}"
        properties = ET.SubElement(collision, f"{drake}proximity_properties")
        ET.SubElement(properties, f"{drake}mu_dynamic", value=f"{ROBOT_FRICTION:g}")
        ET.SubElement(properties, f"{drake}mu_static", value=f"{ROBOT_FRICTION:g}")


def _absolute_mesh_paths(root, folder: Path) -> None:
    """Mesh filenames that are paths made ``file://`` URLs (the text is parsed without its
    folder, and Drake takes no bare paths then)."""
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name and "://" not in name:
            path = Path(name) if Path(name).is_absolute() else folder / name
            mesh.set("filename", path.resolve().as_uri())


def derive_sole_corners(config) -> list[list[float]]:
    """[m] the 4 corners of the bottom face of the left foot's collision box, in the foot
    frame (front-left, front-right, back-left, back-right): the sole of a config with
    ``sole_corners: []``.

    Raises:
        ConfigError: the foot has no collision box (name the fix: list the corners).
    """
    path = resolve_model_file(config)
    root = _parse_xml(config, path)
    foot = config.left_foot_body
    for link in root.iter("link"):
        if link.get("name") != foot:
            continue
        for collision in link.findall("collision"):
            box = collision.find("geometry/box")
            if box is None:
                continue
            size = np.array([float(v) for v in box.get("size", "").split()])
            origin = collision.find("origin")
            xyz = np.zeros(3) if origin is None else \
                np.array([float(v) for v in origin.get("xyz", "0 0 0").split()])
            rpy = np.zeros(3) if origin is None else \
                np.array([float(v) for v in origin.get("rpy", "0 0 0").split()])
            if size.shape != (3,) or np.any(np.abs(rpy) > 1e-9):
                continue
            hx, hy, hz = size / 2.0
            z = xyz[2] - hz
            return [[xyz[0] + sx * hx, xyz[1] + sy * hy, z]
                    for sx, sy in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
        raise ConfigError(f"{config.where}sole_corners=[]: the foot {foot!r} has no "
                          "axis-aligned collision box to take the sole from; list "
                          "sole_corners (the sole's contact points in the foot frame)")
    raise ConfigError(f"{config.where}sole_corners=[]: the model has no link {foot!r} "
                      "(left_foot_body)")


def AddMissingSoleFrames(plant, config, instance) -> list[str]:
    """With ``config.add_sole_frames``: add each sole frame of ``config`` that ``instance``
    lacks, fixed to its foot at the mean of the sole corners with the foot's axes; returns
    the names added (a misspelt frame of a config without it stays an error)."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.tree import FixedOffsetFrame

    added = []
    if not config.add_sole_frames:
        return added
    for foot, sole in zip(config.foot_bodies, config.sole_frames):
        if plant.HasFrameNamed(sole, instance) or not plant.HasBodyNamed(foot, instance):
            continue
        body = plant.GetBodyByName(foot, instance)
        plant.AddFrame(FixedOffsetFrame(sole, body.body_frame(),
                                        RigidTransform(config.sole_center)))
        added.append(sole)
    return added


def urdf_effort_limits(config, path: Path) -> dict[str, float]:
    """Joint name → ``<limit effort>`` [N m] of a URDF (empty for other formats)."""
    if path.suffix.lower() != ".urdf":
        return {}
    efforts = {}
    for joint in _parse_xml(config, path).iter("joint"):
        limit = joint.find("limit")
        if limit is not None and limit.get("effort") is not None:
            efforts[joint.get("name")] = float(limit.get("effort"))
    return efforts


def passive_joints(plant, instance) -> list[str]:
    """Joints of ``instance`` with degrees of freedom and no actuator (the floating base
    aside)."""
    actuated = {plant.get_joint_actuator(i).joint().index()
                for i in plant.GetJointActuatorIndices()}
    return [plant.get_joint(j).name() for j in plant.GetJointIndices(instance)
            if plant.get_joint(j).num_velocities() > 0
            and plant.get_joint(j).index() not in actuated
            and plant.get_joint(j).type_name() != "quaternion_floating"]


def AddMissingActuators(plant, config, instance, path: Path) -> list[str]:
    """With ``config.actuation == "all_joints"``: an actuator on every passive joint of
    ``instance`` (:func:`passive_joints`), effort limit ``config.torque_limits`` or the
    URDF's effort; returns the joints actuated. With ``"model"``: warns once naming the
    passive joints (they are left passive).

    Raises:
        ConfigError: a joint to actuate without a positive effort limit anywhere.
    """
    passive = passive_joints(plant, instance)
    if config.actuation == "model":
        if passive:
            warnings.warn(f"{config.where}{len(passive)} joints of the model have no "
                          f"actuator and stay passive: {passive} (actuation: all_joints "
                          "actuates them)", stacklevel=2)
        return []
    efforts = urdf_effort_limits(config, path)
    for name in passive:
        limit = config.torque_limits.get(name, efforts.get(name, 0.0))
        if not np.isfinite(limit) or limit <= 0.0:
            raise ConfigError(f"{config.where}actuation=all_joints: joint {name!r} has no "
                              "effort limit in the model; give it one in torque_limits")
        plant.AddJointActuator(f"{name}_actuator", plant.GetJointByName(name, instance),
                               float(limit))
    return passive


def model_digest(prepared: PreparedModel) -> str:
    """A short digest of what is parsed (for caches and messages)."""
    data = prepared.text if prepared.text is not None else prepared.path.read_text()
    return hashlib.sha256(data.encode()).hexdigest()[:12]
