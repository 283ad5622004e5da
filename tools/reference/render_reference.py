"""Renders a reference of a pelt scene with Blender's Cycles: explicit strands, path traced.

    blender -b --factory-startup --python tools/reference/render_reference.py -- \
        --scene SCENE.json --out OUT.png [--points POINTS.ply --seed N] [--bare] \
        [--samples N] [--timing OUT.json]

--points: the scene's sampling points and tilts (`pelt sample SCENE -o POINTS.ply`); one tuft of
the scene's material stands at each (grooms.py). --bare: the body alone, white Lambertian 0.8 as
pelt draws a scene with no unit and no BTF. The lights are the scene's own: its key light (a
sun) and its constant environment entry ({"type": "environment", "color": ...}, the world
background; none: a black world), the camera pelt's own (pelt_scene.camera), the film transparent.

Units: pelt's Lambert shades albedo x cos x colour; Cycles' sun gives albedo x cos x strength / pi
(a diffuse BSDF is albedo / pi), so the sun's strength is pi x the light's colour: one global
exposure factor, the same for every scene (README.md). An environment of radiance L gives both
albedo x L on a Lambertian surface, so the world's colour is the environment's, with strength
EXPOSURE / pi = 1. Only constant environments can be rendered here (skies and images are refused).
"""

import argparse
import json
import math
import os
import sys
import time

import bpy
import numpy as np
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import grooms  # noqa: E402
import pelt_scene  # noqa: E402

EXPOSURE = math.pi        # Cycles sun strength per unit of pelt light colour
BARE_ALBEDO = 0.8         # pelt's bare-mesh Lambert albedo
HAIR_ROUGHNESS = {"fur": 0.30, "carpet": 0.45, "towel": 0.60}
VARIATION = {"fur": 0.18, "carpet": 0.10, "towel": 0.06}  # half-width of the uniform albedo scale


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="render_reference.py")
    ap.add_argument("--scene", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--points")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bare", action="store_true")
    ap.add_argument("--samples", type=int, default=64)
    ap.add_argument("--adaptive-threshold", type=float, default=0.005,
                    help="Cycles' adaptive sampling threshold (0: every pixel gets every sample); "
                         "0.02 left the fur's pixels noisy enough to hide its strands' coherence")
    ap.add_argument("--points-per-strand", type=int, default=8)
    ap.add_argument("--timing")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--holdout-body", action="store_true",
                    help="The body a holdout: the film's alpha is then the strands' coverage alone "
                         "(what of the body shows between them is transparent)")
    ap.add_argument("--noise-seed", type=int, default=0,
                    help="Cycles' sampling seed: two renders of one groom differing only in it "
                         "measure the path tracer's own noise")
    a = ap.parse_args(argv)
    if not a.bare and not a.points:
        ap.error("--points is needed unless --bare")
    return a


def setup_render(scene, cam, samples, threads, noise_seed=0, adaptive_threshold=0.005):
    s = bpy.context.scene
    s.render.engine = "CYCLES"
    s.cycles.device = "CPU"
    s.cycles.samples = samples
    s.cycles.use_adaptive_sampling = adaptive_threshold > 0
    s.cycles.adaptive_threshold = adaptive_threshold
    s.cycles.use_denoising = False  # Debian's Blender 3.4 is built without OpenImageDenoise
    s.cycles.max_bounces = 8
    s.cycles.diffuse_bounces = 3
    s.cycles.glossy_bounces = 4
    s.cycles.transmission_bounces = 8
    s.cycles.transparent_max_bounces = 8
    s.cycles.sample_clamp_indirect = 10.0
    s.cycles.seed = noise_seed
    s.cycles_curves.shape = "RIBBONS"  # sub-pixel fibres: flat ribbons, much cheaper than 3D curves
    s.cycles_curves.subdivisions = 2
    s.render.film_transparent = True
    s.render.resolution_x, s.render.resolution_y = cam["width"], cam["height"]
    s.render.resolution_percentage = 100
    s.render.pixel_aspect_x = s.render.pixel_aspect_y = 1
    if threads > 0:
        s.render.threads_mode = "FIXED"
        s.render.threads = threads
    s.view_settings.view_transform = "Standard"
    s.view_settings.look = "None"
    s.view_settings.exposure = 0
    s.view_settings.gamma = 1
    s.display_settings.display_device = "sRGB"
    s.render.image_settings.file_format = "PNG"
    s.render.image_settings.color_mode = "RGBA"
    s.render.image_settings.color_depth = "8"
    s.render.image_settings.compression = 90


def add_camera(cam):
    data = bpy.data.cameras.new("pelt_camera")
    data.sensor_fit = "VERTICAL"
    if cam["orthographic"]:
        data.type = "ORTHO"
        data.ortho_scale = cam["ortho_height"] * max(1.0, cam["width"] / cam["height"])
        data.sensor_fit = "AUTO"
    else:
        data.type = "PERSP"
        data.sensor_height = 24.0
        data.lens = 0.5 * data.sensor_height / math.tan(0.5 * cam["fov_y"])
    data.clip_start = cam["radius"] * 1e-3
    data.clip_end = cam["radius"] * 1e3 + 10.0 * math.dist(cam["eye"], cam["center"])
    obj = bpy.data.objects.new("pelt_camera", data)
    r, u, f, e = cam["right"], cam["up"], cam["forward"], cam["eye"]
    obj.matrix_world = Matrix(((r[0], u[0], -f[0], e[0]), (r[1], u[1], -f[1], e[1]),
                               (r[2], u[2], -f[2], e[2]), (0, 0, 0, 1)))
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.scene.camera = obj


def environment_of(scene):
    """The world's RGB radiance: the sum of the scene's constant environment entries."""
    env = [0.0, 0.0, 0.0]
    for light in scene["lights"]:
        if light.get("type", "directional") != "environment":
            continue
        if any(k in light for k in ("image", "zenith", "horizon", "ground")):
            sys.exit("render_reference.py: %s: only constant environments (\"color\") can be rendered"
                     % scene["file"])
        col, k = light.get("color", [1, 1, 1]), light.get("intensity", 1.0)
        env = [e + k * c for e, c in zip(env, col)]
    return env


def add_lights(scene):
    for i, light in enumerate(scene["lights"]):
        if light.get("type", "directional") == "environment":
            continue
        col = light.get("color", [1, 1, 1])
        strength = max(col)
        if light.get("type", "directional") == "directional":
            data = bpy.data.lights.new("key%d" % i, "SUN")
            data.angle = math.radians(0.5)
            data.energy = EXPOSURE * strength
        else:
            data = bpy.data.lights.new("key%d" % i, "POINT")
            data.shadow_soft_size = 0.0
            data.energy = EXPOSURE * strength * 4.0 * math.pi  # W -> radiant intensity (x 1/(4 pi))
        data.color = [c / strength for c in col] if strength > 0 else [0, 0, 0]
        obj = bpy.data.objects.new("key%d" % i, data)
        if light.get("type", "directional") == "directional":
            d = Vector(light.get("direction", [0.3, 0.6, 0.75])).normalized()
            obj.rotation_euler = d.to_track_quat("Z", "Y").to_euler()
        else:
            obj.location = light.get("position", [0, 2, 2])
        bpy.context.scene.collection.objects.link(obj)
    world = bpy.data.worlds.new("environment")
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (*environment_of(scene), 1)
    bg.inputs["Strength"].default_value = EXPOSURE / math.pi
    bpy.context.scene.world = world


def diffuse_material(name, albedo):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nt = m.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    d = nt.nodes.new("ShaderNodeBsdfDiffuse")
    d.inputs["Color"].default_value = (*albedo, 1)
    d.inputs["Roughness"].default_value = 0.0
    nt.links.new(d.outputs["BSDF"], out.inputs["Surface"])
    return m


def hair_material(preset):
    m = bpy.data.materials.new("hair_" + preset)
    m.use_nodes = True
    nt = m.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    h = nt.nodes.new("ShaderNodeBsdfHairPrincipled")
    h.parametrization = "COLOR"
    h.inputs["Roughness"].default_value = HAIR_ROUGHNESS[preset]
    h.inputs["Radial Roughness"].default_value = HAIR_ROUGHNESS[preset]
    h.inputs["Coat"].default_value = 0.0
    h.inputs["IOR"].default_value = 1.55
    # Per-strand albedo: the preset's colour times a uniform 1 +- VARIATION (about the spread of
    # the model's exp(0.18 g)), from the strand's random number; guard hairs are not told apart.
    info = nt.nodes.new("ShaderNodeHairInfo")
    k = nt.nodes.new("ShaderNodeMath")
    k.operation = "MULTIPLY_ADD"
    k.inputs[1].default_value = 2 * VARIATION[preset]
    k.inputs[2].default_value = 1 - VARIATION[preset]
    nt.links.new(info.outputs["Random"], k.inputs[0])
    col = nt.nodes.new("ShaderNodeVectorMath")
    col.operation = "SCALE"
    col.inputs[0].default_value = grooms.BASE_ALBEDO[preset]
    nt.links.new(k.outputs[0], col.inputs["Scale"])
    nt.links.new(col.outputs[0], h.inputs["Color"])
    nt.links.new(h.outputs["BSDF"], out.inputs["Surface"])
    return m


def add_body(pos, tris, material):
    mesh = bpy.data.meshes.new("body")
    mesh.from_pydata(pos, [], tris)
    mesh.polygons.foreach_set("use_smooth", [True] * len(mesh.polygons))
    mesh.materials.append(material)
    obj = bpy.data.objects.new("body", mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def add_strands(points, radius, albedo, material):
    """Strands as a mesh of edge chains turned into curves by geometry nodes (fast for 10^5-10^6
    strands), with the radius as a point attribute (the albedo comes from the material)."""
    S, n, _ = points.shape
    mesh = bpy.data.meshes.new("strands")
    mesh.vertices.add(S * n)
    mesh.vertices.foreach_set("co", points.reshape(-1).astype(np.float32))
    idx = np.arange(S * n).reshape(S, n)
    edges = np.stack([idx[:, :-1], idx[:, 1:]], -1).reshape(-1)
    mesh.edges.add(S * (n - 1))
    mesh.edges.foreach_set("vertices", edges.astype(np.int32))
    rad = mesh.attributes.new("radius_in", "FLOAT", "POINT")
    rad.data.foreach_set("value", radius.reshape(-1).astype(np.float32))
    mesh.update()
    src = bpy.data.objects.new("strand_chains", mesh)
    bpy.context.scene.collection.objects.link(src)
    src.hide_render = True
    # Cycles renders curves as hair only from a Curves object: an empty one whose geometry
    # nodes fetch the chains, turn them into curves and set their radius and material.
    obj = bpy.data.objects.new("strands", bpy.data.hair_curves.new("strands"))
    bpy.context.scene.collection.objects.link(obj)

    g = bpy.data.node_groups.new("to_curves", "GeometryNodeTree")
    g.inputs.new("NodeSocketGeometry", "Geometry")
    g.outputs.new("NodeSocketGeometry", "Geometry")
    gi, go = g.nodes.new("NodeGroupInput"), g.nodes.new("NodeGroupOutput")
    m2c = g.nodes.new("GeometryNodeMeshToCurve")
    setr = g.nodes.new("GeometryNodeSetCurveRadius")
    named = g.nodes.new("GeometryNodeInputNamedAttribute")
    named.data_type = "FLOAT"
    named.inputs["Name"].default_value = "radius_in"
    setm = g.nodes.new("GeometryNodeSetMaterial")
    setm.inputs["Material"].default_value = material
    info = g.nodes.new("GeometryNodeObjectInfo")
    info.transform_space = "RELATIVE"
    info.inputs["Object"].default_value = src
    g.links.new(info.outputs["Geometry"], m2c.inputs["Mesh"])
    g.links.new(m2c.outputs["Curve"], setr.inputs["Curve"])
    # The float output: the node has one "Attribute" output per data type, and outputs["Attribute"]
    # is the first (the vector one), unavailable for FLOAT. Linked to it, Set Curve Radius kept the
    # Curves default of 0.005 for every strand whatever its radius (the references and acquisitions
    # made before session 11 have that width; docs/references.md).
    float_out = next(o for o in named.outputs if o.type == "VALUE")
    g.links.new(float_out, setr.inputs["Radius"])
    g.links.new(setr.outputs["Curve"], setm.inputs["Geometry"])
    g.links.new(setm.outputs["Geometry"], go.inputs[0])
    obj.data.materials.append(material)
    mod = obj.modifiers.new("to_curves", "NODES")
    mod.node_group = g
    check_radius(obj, radius)
    return obj


def check_radius(obj, radius):
    """Stops unless the evaluated curves carry the strands' radii (a wrong socket once left every
    strand at the Curves default of 0.005 without a word)."""
    data = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    want = np.asarray(radius, dtype=np.float32).reshape(-1)
    got = np.empty(len(want), dtype=np.float32)
    if "radius" not in data.attributes or len(data.attributes["radius"].data) != len(want):
        raise RuntimeError("render_reference: the strands' curves have no radius per point")
    data.attributes["radius"].data.foreach_get("value", got)
    if not np.allclose(got, want, rtol=1e-5, atol=1e-9):
        raise RuntimeError("render_reference: the strands' radius did not reach Cycles (%.4g given, "
                           "%.4g evaluated)" % (float(want.mean()), float(got.mean())))


def resample(points, radius, count):
    """Keeps `count` of each strand's points (root and tip included)."""
    n = points.shape[1]
    if count >= n:
        return points, radius
    keep = np.unique(np.round(np.linspace(0, n - 1, count)).astype(int))
    return points[:, keep], radius[:, keep]


def main():
    a = parse_args()
    t0, c0 = time.time(), time.process_time()
    scene = pelt_scene.load_scene(a.scene)
    pos, tris = pelt_scene.load_mesh(scene["mesh_path"])
    cam = pelt_scene.camera(scene, pos)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    setup_render(scene, cam, a.samples, a.threads, a.noise_seed, a.adaptive_threshold)
    add_camera(cam)
    add_lights(scene)
    info = {"scene": os.path.relpath(a.scene, os.path.dirname(os.path.abspath(a.out))),
            "blender": bpy.app.version_string, "samples": a.samples,
            "adaptive_threshold": a.adaptive_threshold, "noise_seed": a.noise_seed,
            "exposure": EXPOSURE, "environment": environment_of(scene)}
    if a.bare:
        add_body(pos, tris, diffuse_material("bare", (BARE_ALBEDO,) * 3))
        info["kind"] = "bare"
    else:
        preset = grooms.preset_of(scene)
        roots, normals, tilts = grooms.read_points_ply(a.points)
        thetas = [160, 130, 90, 40, 10]
        if scene["unit_path"]:
            with open(os.path.join(scene["unit_path"], "unit.json")) as f:
                thetas = [v["theta_deg"] for v in json.load(f)["views"]]
        L = scene["micropolygons"]["size"] * cam["length"]
        scale = L / grooms.unit_extent(preset, thetas)
        pts, rad, alb = grooms.build_groom(preset, roots, normals, tilts, scale, a.seed)
        pts, rad = resample(pts, rad, a.points_per_strand)
        skin = 0.5 * np.asarray(grooms.BASE_ALBEDO[preset])
        body = add_body(pos, tris, diffuse_material("skin", tuple(skin)))
        body.is_holdout = a.holdout_body
        add_strands(pts, rad, alb, hair_material(preset))
        info.update({"kind": "groom", "material": preset, "seed": a.seed, "tufts": len(roots),
                     "holdout_body": a.holdout_body, "strands": int(pts.shape[0]), "points_per_strand": int(pts.shape[1]),
                     "strand_scale": scale, "micropolygon_height": L})
    t1, c1 = time.time(), time.process_time()
    bpy.context.scene.render.filepath = os.path.abspath(a.out)
    bpy.ops.render.render(write_still=True)
    t2, c2 = time.time(), time.process_time()
    # Wall-clock seconds depend on what else the machine runs; CPU seconds (all threads) less so.
    info.update({"setup_s": round(t1 - t0, 2), "render_s": round(t2 - t1, 2),
                 "setup_cpu_s": round(c1 - c0, 2), "render_cpu_s": round(c2 - c1, 2),
                 "threads": bpy.context.scene.render.threads, "resolution": [cam["width"], cam["height"]]})
    if a.timing:
        with open(a.timing, "w") as f:
            json.dump(info, f, indent=2)
            f.write("\n")
    print("reference: %s: %.1f s set-up, %.1f s render" % (a.out, t1 - t0, t2 - t1))


if __name__ == "__main__":
    main()
