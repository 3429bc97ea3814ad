"""Export a Blender scene with a fluid (Mantaflow) domain as a Plume scene file.

Run headless with Blender 3.x or 4.x:

    blender -b scene.blend --python export_plume_scene.py -- OUT_DIR \
        [--domain NAME] [--camera NAME] [--frames A:B] [--name NAME] [--output FILE]

The domain's cache must be baked already (OpenVDB format). The script writes
OUT_DIR/scene.json (or --output), pointing at the Mantaflow data cache files
`<cache>/data/fluid_data_####.vdb` by a path relative to the scene file's folder.

Emitted schema (Plume scene file version 1, docs/formats.md "Scene files"):

    {
      "plume_scene": 1,
      "name": str,
      "frames": {"start": int, "end": int, "fps": float},
      "volume": {
        "type": "vdb",
        "files": "relative/or/absolute/data/fluid_data_####.vdb",
        "world_from_file": {"translate": [x, y, z]}      # unrotated, unscaled domains
                         | {"matrix": [[4 rows of 4]]},   # otherwise
        "velocity_layout": "staggered",
        "units": {"velocity_scale": cell * 2.5 * time_scale,
                  "temperature_scale": 1000.0, "temperature_offset": 300.0}
      },
      "medium": {
        "albedo": [r, g, b], "g": anisotropy, "extinction_scale": density,
        "emission": {"model": "cycles_blackbody", "channel": "flame", "scale": b,
                     "temperature_scale": K * (max - ignition),
                     "temperature_offset": K * ignition, "threshold": 0.01}   # fire only
      },
      "camera": {
        "width": int, "height": int, "sensor_fit": "auto" | "horizontal" | "vertical",
        "focal_length_mm": f, "sensor_mm": s, "shift": [x, y], "clip": [near, far],
        "matrix_world": [[...]]                        # a camera that never moves
        | "frames": [{"frame": n, "matrix_world": [[...]],
                      ...intrinsics that differ from the first frame...}]
      },
      "lights": [
        {"name": str, "type": "directional", "direction": [x, y, z],
         "color": [r, g, b], "intensity": sun strength (W/m^2)},
        {"name": str, "type": "point", "position": [x, y, z], "color": [r, g, b],
         "intensity": power / (4 pi^2) (W/sr, Cycles' point-light radiant intensity),
         "inverse_square": true},
        ... animated lights add "keyframes": [{"frame": n, <changed fields>}, ...] ...,
        {"name": "World", "type": "ambient", "color": world colour x strength, "intensity": 1}
      ],
      "background": world colour x strength
    }

World axes are Blender's (Z up); matrices are row-major with the translation in the last
column; a camera looks along its local -Z with +Y up.

Mantaflow writes OpenVDB files whose transform is a pure scale by the voxel size: the centre of
voxel ijk sits at ijk * voxel_size. In Blender the centre of cell ijk is at
domain_min + (ijk + 0.5) * cell in the domain object's space, so `world_from_file` is
matrix_world . translate(domain_min + cell / 2) . scale(local cell / voxel size).
"""

import json
import math
import os
import sys

try:
    import bpy
    from mathutils import Matrix, Vector
except ImportError:  # checked at run time so the file also compiles outside Blender
    bpy = None

SCHEMA_VERSION = 1
TOLERANCE = 1e-6


# ----------------------------------------------------------------------------------------------
# arguments and messages


def log(*args):
    print("[export_plume_scene]", *args, flush=True)


def warn(*args):
    print("[export_plume_scene] warning:", *args, flush=True)


class ExportError(Exception):
    """A scene Plume cannot describe; the message says what to change."""


def parse_args(argv):
    opts = {"out_dir": None, "domain": None, "camera": None, "frames": None, "name": None,
            "output": None}
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in ("--domain", "--camera", "--frames", "--name", "--output"):
            if i + 1 >= len(argv):
                raise ExportError("option %s needs a value" % a)
            opts[a[2:]] = argv[i + 1]
            i += 2
            continue
        if a.startswith("--"):
            raise ExportError("unknown option %s" % a)
        if opts["out_dir"] is not None:
            raise ExportError("more than one output folder given (%s, %s)" % (opts["out_dir"], a))
        opts["out_dir"] = a
        i += 1
    if opts["out_dir"] is None:
        raise ExportError("usage: blender -b scene.blend --python export_plume_scene.py -- OUT_DIR "
                          "[--domain NAME] [--camera NAME] [--frames A:B] [--name NAME] [--output FILE]")
    if opts["frames"] is not None:
        parts = opts["frames"].split(":")
        if len(parts) != 2 or not all(p.strip().lstrip("-").isdigit() for p in parts):
            raise ExportError("--frames expects A:B (inclusive), got %r" % opts["frames"])
        opts["frames"] = (int(parts[0]), int(parts[1]))
        if opts["frames"][1] < opts["frames"][0]:
            raise ExportError("--frames end %d is before start %d" % (opts["frames"][1], opts["frames"][0]))
    opts["out_dir"] = os.path.abspath(opts["out_dir"])
    return opts


# ----------------------------------------------------------------------------------------------
# small helpers


def rows(m):
    """A 4x4 mathutils matrix as 4 rows of 4 floats (row-major, translation last column)."""
    return [[float(m[r][c]) for c in range(4)] for r in range(4)]


def vec(v, n=3):
    return [float(v[i]) for i in range(n)]


def close(a, b, tol=TOLERANCE):
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(close(x, y, tol) for x, y in zip(a, b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(close(a[k], b[k], tol) for k in a)
    if isinstance(a, float) or isinstance(b, float):
        return abs(a - b) <= tol * max(1.0, abs(a), abs(b))
    return a == b


def frame_set(scene, frame):
    """scene.frame_set that tolerates the Python error Mantaflow leaks on evaluation.

    Evaluating a fluid modifier can leave "'NoneType' object has no attribute
    'getDataPointer'" set inside Mantaflow's embedded Python; bpy then raises SystemError from
    frame_set although the evaluation finished."""
    try:
        scene.frame_set(frame)
    except SystemError as exc:
        warn("ignored a Python error leaked by Mantaflow at frame %d: %s" % (frame, exc))


def input_value(node, name, size=None):
    """Default value of a node input (colours trimmed to RGB); warns when the input is linked,
    because a texture or attribute feeding it cannot be exported as one number."""
    sock = node.inputs.get(name)
    if sock is None:
        return None
    if sock.is_linked:
        warn("node '%s' input '%s' is driven by a link; exporting its unlinked value" % (node.name, name))
    value = sock.default_value
    if size is not None:
        return vec(value, size)
    return float(value)


def linked_node(socket):
    return socket.links[0].from_node if socket.is_linked else None


def active_output(node_tree, kind):
    outputs = [n for n in node_tree.nodes if n.type == kind]
    for n in outputs:
        if getattr(n, "is_active_output", False):
            return n
    return outputs[0] if outputs else None


# ----------------------------------------------------------------------------------------------
# scene parts


def find_domain(scene, name):
    domains = []
    for obj in scene.objects:
        for mod in obj.modifiers:
            if mod.type == 'FLUID' and mod.fluid_type == 'DOMAIN':
                domains.append((obj, mod))
    if name is not None:
        for obj, mod in domains:
            if obj.name == name:
                return obj, mod
        raise ExportError("no fluid domain named %r (domains: %s)" %
                          (name, ", ".join(o.name for o, _ in domains) or "none"))
    if not domains:
        raise ExportError("the scene has no fluid domain (an object with a Fluid modifier of type Domain)")
    if len(domains) > 1:
        warn("several fluid domains (%s); exporting %s (choose with --domain)" %
             (", ".join(o.name for o, _ in domains), domains[0][0].name))
    return domains[0]


def frame_range(scene, settings, requested):
    start, end = scene.frame_start, scene.frame_end
    if requested is not None:
        start, end = requested
    cache_start, cache_end = settings.cache_frame_start, settings.cache_frame_end
    if start < cache_start or end > cache_end:
        clipped = (max(start, cache_start), min(end, cache_end))
        warn("frames %d-%d reach outside the fluid cache range %d-%d; exporting %d-%d" %
             (start, end, cache_start, cache_end, clipped[0], clipped[1]))
        start, end = clipped
    if end < start:
        raise ExportError("no frame lies inside both the requested range and the fluid cache range")
    return start, end


def export_volume(scene, domain, settings, out_dir, first_frame, last_frame):
    if settings.domain_type != 'GAS':
        raise ExportError("domain %r is a %s domain; Plume reads smoke/fire (GAS) domains" %
                          (domain.name, settings.domain_type))
    if settings.cache_data_format != 'OPENVDB':
        raise ExportError("domain %r caches as %s; set Cache > Format Volumes to OpenVDB and rebake" %
                          (domain.name, settings.cache_data_format))
    if settings.use_adaptive_domain:
        warn("adaptive domain is on: the grid moves every frame but the scene file holds one "
             "world_from_file; turn Adaptive Domain off and rebake for correct placement")
    if getattr(settings, "use_noise", False):
        warn("the noise (high-resolution) cache is not exported; Plume reads the base data cache")

    cache_dir = os.path.normpath(bpy.path.abspath(settings.cache_directory))
    data_dir = os.path.join(cache_dir, "data")
    missing = [f for f in range(first_frame, last_frame + 1)
               if not os.path.exists(os.path.join(data_dir, "fluid_data_%04d.vdb" % f))]
    if len(missing) == last_frame - first_frame + 1:
        raise ExportError("no baked OpenVDB files fluid_data_####.vdb in %s for frames %d-%d; bake the domain first" %
                          (data_dir, first_frame, last_frame))
    if missing:
        warn("%d frames have no cache file (first: %d)" % (len(missing), missing[0]))
    pattern = os.path.join(data_dir, "fluid_data_####.vdb")
    files = os.path.relpath(pattern, out_dir)

    frame_set(scene, first_frame)
    evaluated = domain.evaluated_get(bpy.context.evaluated_depsgraph_get())
    eval_settings = [m for m in evaluated.modifiers if m.type == 'FLUID'][0].domain_settings
    resolution = [int(r) for r in eval_settings.domain_resolution]
    cell_world = vec(eval_settings.cell_size)
    if min(resolution) <= 0 or min(cell_world) <= 0.0:
        raise ExportError("domain %r reports resolution %s and cell size %s; bake it first" %
                          (domain.name, resolution, cell_world))

    # Domain box and cells in the object's own space; the VDB voxel size is the world cell.
    corners = [Vector(c) for c in domain.bound_box]
    local_min = Vector([min(c[i] for c in corners) for i in range(3)])
    local_max = Vector([max(c[i] for c in corners) for i in range(3)])
    local_cell = [(local_max[i] - local_min[i]) / resolution[i] for i in range(3)]
    origin = Vector([local_min[i] + 0.5 * local_cell[i] for i in range(3)])
    scale = Matrix.Diagonal([local_cell[i] / cell_world[i] for i in range(3)] + [1.0])
    world_from_file = domain.matrix_world @ Matrix.Translation(origin) @ scale
    linear = world_from_file.to_3x3()
    if all(abs(linear[r][c] - (1.0 if r == c else 0.0)) <= TOLERANCE for r in range(3) for c in range(3)):
        transform = {"translate": vec(world_from_file.translation)}
    else:
        transform = {"matrix": rows(world_from_file)}
        warn("domain %r is rotated or scaled: world_from_file is a full matrix; check its placement" % domain.name)

    time_scale = float(getattr(settings, "time_scale", 1.0))
    volume = {
        "type": "vdb",
        "files": files,
        "world_from_file": transform,
        "velocity_layout": "staggered",
        "units": {
            # Mantaflow velocity is cells per Mantaflow time unit; one second is 2.5 time units
            # (a frame is 0.1 * 25 / fps), so world units per second = v * cell * 2.5 * time scale.
            "velocity_scale": cell_world[0] * 2.5 * time_scale,
            # Mantaflow heat is dimensionless with ambient 0.
            "temperature_scale": 1000.0,
            "temperature_offset": 300.0,
        },
    }
    log("domain %s: resolution %s, cell %.6g, cache %s" % (domain.name, resolution, cell_world[0], pattern))
    return volume


def export_medium(domain, settings):
    medium = {"albedo": [0.8, 0.8, 0.8], "g": 0.0, "extinction_scale": 1.0}
    mat = domain.active_material
    if mat is None or not mat.use_nodes:
        warn("domain %r has no node material; exporting albedo 0.8, g 0, extinction scale 1" % domain.name)
        return medium
    out = active_output(mat.node_tree, 'OUTPUT_MATERIAL')
    node = linked_node(out.inputs["Volume"]) if out is not None else None
    if node is None:
        warn("material %r has nothing connected to Volume; using defaults" % mat.name)
        return medium
    if node.type == 'PRINCIPLED_VOLUME':
        color = input_value(node, "Color", 3)
        density = input_value(node, "Density")
        absorption = input_value(node, "Absorption Color", 3) or [0.0, 0.0, 0.0]
        medium["g"] = input_value(node, "Anisotropy")
        # Cycles: scattering = density * colour, absorption = density * (1 - colour) * (1 - absorption colour).
        extinction = [c + (1.0 - c) * (1.0 - a) for c, a in zip(color, absorption)]
        medium["albedo"] = [c / e if e > 0.0 else 0.0 for c, e in zip(color, extinction)]
        mean_extinction = sum(extinction) / 3.0
        if max(extinction) - min(extinction) > TOLERANCE:
            warn("the absorption colour makes extinction depend on the channel; exporting its mean")
        medium["extinction_scale"] = density * mean_extinction
        if (input_value(node, "Emission Strength") or 0.0) > 0.0:
            warn("Principled Volume emission colour/strength is not exported (only blackbody)")
        blackbody = input_value(node, "Blackbody Intensity") or 0.0
        if blackbody > 0.0:
            kelvin = input_value(node, "Temperature")
            ignition = float(settings.flame_ignition)
            max_temp = float(settings.flame_max_temp)
            # Blender's render temperature: flame > 0.01 ? ignition + flame * (max - ignition) : 0,
            # times the material's temperature.
            medium["emission"] = {
                "model": "cycles_blackbody",
                "channel": "flame",
                "scale": blackbody,
                "temperature_scale": kelvin * (max_temp - ignition),
                "temperature_offset": kelvin * ignition,
                "threshold": 0.01,
            }
    elif node.type == 'VOLUME_SCATTER':
        medium["albedo"] = input_value(node, "Color", 3)
        medium["extinction_scale"] = input_value(node, "Density")
        medium["g"] = input_value(node, "Anisotropy")
    else:
        warn("volume shader %r (%s) is not understood; using defaults" % (node.name, node.type))
    if not -1.0 < medium["g"] < 1.0:
        medium["g"] = max(-0.99, min(0.99, medium["g"]))
        warn("anisotropy clamped to %.2f" % medium["g"])
    return medium


def camera_intrinsics(scene, cam):
    data = cam.data
    if data.type != 'PERSP':
        raise ExportError("camera %r is %s; Plume cameras are perspective" % (cam.name, data.type))
    render = scene.render
    if abs(render.pixel_aspect_x - render.pixel_aspect_y) > TOLERANCE:
        warn("non-square pixel aspect %g:%g is not exported (Plume pixels are square)" %
             (render.pixel_aspect_x, render.pixel_aspect_y))
    fit = data.sensor_fit
    sensor = data.sensor_height if fit == 'VERTICAL' else data.sensor_width
    return {
        "sensor_fit": fit.lower(),
        "focal_length_mm": float(data.lens),
        "sensor_mm": float(sensor),
        "shift": [float(data.shift_x), float(data.shift_y)],
        "clip": [float(data.clip_start), float(data.clip_end)],
    }


def export_camera(scene, cam, first_frame, last_frame):
    pct = scene.render.resolution_percentage / 100.0
    width = max(1, int(round(scene.render.resolution_x * pct)))
    height = max(1, int(round(scene.render.resolution_y * pct)))
    frames = []
    for f in range(first_frame, last_frame + 1):
        frame_set(scene, f)
        frames.append({"frame": f, "matrix_world": rows(cam.matrix_world),
                       "intrinsics": camera_intrinsics(scene, cam)})
    base = frames[0]["intrinsics"]
    camera = {"width": width, "height": height}
    camera.update(base)
    moving = any(not close(f["matrix_world"], frames[0]["matrix_world"]) for f in frames)
    changing = any(not close(f["intrinsics"], base) for f in frames)
    if not moving and not changing:
        camera["matrix_world"] = frames[0]["matrix_world"]
        return camera
    entries = []
    for f in frames:
        entry = {"frame": f["frame"], "matrix_world": f["matrix_world"]}
        intr = f["intrinsics"]
        if not close([intr["focal_length_mm"], intr["sensor_mm"]], [base["focal_length_mm"], base["sensor_mm"]]) \
                or intr["sensor_fit"] != base["sensor_fit"]:
            # focal length and sensor travel together: the reader pairs them per entry.
            entry["focal_length_mm"] = intr["focal_length_mm"]
            entry["sensor_mm"] = intr["sensor_mm"]
            entry["sensor_fit"] = intr["sensor_fit"]
        if not close(intr["shift"], base["shift"]):
            entry["shift"] = intr["shift"]
        if not close(intr["clip"], base["clip"]):
            entry["clip"] = intr["clip"]
        entries.append(entry)
    camera["frames"] = entries
    return camera


def light_record(obj):
    data = obj.data
    record = {"color": vec(data.color)}
    if data.type == 'SUN':
        direction = (obj.matrix_world.to_3x3() @ Vector((0.0, 0.0, -1.0))).normalized()
        record["direction"] = vec(direction)
        record["intensity"] = float(data.energy)  # irradiance, W/m^2
    else:
        record["position"] = vec(obj.matrix_world.translation)
        # Cycles' point light of power P has radiant intensity P / (4 pi^2) W/sr.
        record["intensity"] = float(data.energy) / (4.0 * math.pi * math.pi)
    return record


def export_lights(scene, first_frame, last_frame):
    lights = []
    for obj in scene.objects:
        if obj.type != 'LIGHT' or obj.hide_render:
            continue
        kind = obj.data.type
        if kind == 'SPOT':
            warn("spot light %r exported as a point light (cone ignored)" % obj.name)
        elif kind == 'AREA':
            warn("area light %r is not exported (Plume has point, directional and ambient lights)" % obj.name)
            continue
        elif kind not in ('SUN', 'POINT'):
            warn("light %r of type %s is not exported" % (obj.name, kind))
            continue
        per_frame = []
        for f in range(first_frame, last_frame + 1):
            frame_set(scene, f)
            per_frame.append(light_record(obj))
        light = {"name": obj.name, "type": "directional" if kind == 'SUN' else "point"}
        light.update(per_frame[0])
        if kind != 'SUN':
            light["inverse_square"] = True
        if any(not close(r, per_frame[0]) for r in per_frame):
            keys = []
            for f, r in zip(range(first_frame, last_frame + 1), per_frame):
                key = {"frame": f}
                key.update(r)
                keys.append(key)
            light["keyframes"] = keys
        lights.append(light)
    if not lights:
        warn("no sun or point light is visible in renders")
    return lights


def world_radiance(scene):
    world = scene.world
    if world is None:
        return None
    if world.use_nodes and world.node_tree is not None:
        out = active_output(world.node_tree, 'OUTPUT_WORLD')
        node = linked_node(out.inputs["Surface"]) if out is not None else None
        if node is None:
            return [0.0, 0.0, 0.0]
        if node.type != 'BACKGROUND':
            warn("world shader %r (%s) is not a plain Background; its colour is not exported" %
                 (node.name, node.type))
            return None
        color = input_value(node, "Color", 3)
        strength = input_value(node, "Strength")
        return [c * strength for c in color]
    return vec(world.color)


# ----------------------------------------------------------------------------------------------
# main


def export(opts):
    scene = bpy.context.scene
    domain, mod = find_domain(scene, opts["domain"])
    settings = mod.domain_settings
    first_frame, last_frame = frame_range(scene, settings, opts["frames"])
    cam = scene.camera if opts["camera"] is None else scene.objects.get(opts["camera"])
    if cam is None or cam.type != 'CAMERA':
        raise ExportError("no camera %s" % (repr(opts["camera"]) if opts["camera"] else "set as the scene camera"))

    output = os.path.abspath(opts["output"]) if opts["output"] else os.path.join(opts["out_dir"], "scene.json")
    out_dir = os.path.dirname(output)
    os.makedirs(out_dir, exist_ok=True)
    fps = scene.render.fps / scene.render.fps_base
    doc = {
        "plume_scene": SCHEMA_VERSION,
        "name": opts["name"] or os.path.splitext(os.path.basename(bpy.data.filepath))[0] or scene.name,
        "frames": {"start": first_frame, "end": last_frame, "fps": fps},
        "volume": export_volume(scene, domain, settings, out_dir, first_frame, last_frame),
        "medium": export_medium(domain, settings),
        "camera": export_camera(scene, cam, first_frame, last_frame),
    }
    lights = export_lights(scene, first_frame, last_frame)
    ambient = world_radiance(scene)
    if ambient is not None:
        lights.append({"name": "World", "type": "ambient", "color": ambient, "intensity": 1.0})
        doc["background"] = ambient
    doc["lights"] = lights

    tmp = output + ".tmp%d" % os.getpid()
    try:
        with open(tmp, "w") as fh:
            json.dump(doc, fh, indent=1)
            fh.write("\n")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, output)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    log("wrote %s (frames %d-%d, %d lights)" % (output, first_frame, last_frame, len(lights)))
    return output


def main():
    if bpy is None:
        raise SystemExit("run this script inside Blender: blender -b scene.blend --python "
                         "export_plume_scene.py -- OUT_DIR")
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    try:
        export(parse_args(argv))
    except ExportError as exc:
        print("[export_plume_scene] error:", exc, file=sys.stderr, flush=True)
        sys.exit(3)


if __name__ == "__main__":
    try:
        main()
    except SystemExit:
        raise
    except Exception:
        import traceback
        traceback.print_exc()
        sys.exit(4)
