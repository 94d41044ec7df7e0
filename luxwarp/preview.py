"""A pyvista view of a scene as the renderer sees it (`python -m luxwarp --preview`).

In: a SceneDescription. Out: a window, or a PNG when `screenshot` is given
(offscreen, no display needed). Every shape is tessellated in world space
(instances expanded) and coloured by its material's constant base colour
(textured: grey); area-light shapes are drawn emissive yellow, other lights as
glyphs (point: sphere, spot: cone, distant/sun: arrow), plus the camera frustum,
portals (cyan wireframe) and volume regions (outlined boxes).
"""

from __future__ import annotations

import math

import numpy as np

from .geometry.textures_host import constant_color

DEFAULT_GREY = (0.9, 0.9, 0.9)  # LuxRender's default matte Kd
TEXTURED_GREY = (0.5, 0.5, 0.5)
AREA_YELLOW = (1.0, 0.9, 0.1)
COLOUR_PARAMS = {"matte": ("Kd",), "mattetranslucent": ("Kr", "Kt"), "glossy": ("Kd", "Ks"),
                 "glossy_lossy": ("Kd",), "glossytranslucent": ("Kd",), "metal": (), "shinymetal": ("Kr", "Ks"),
                 "mirror": ("Kr",), "glass": ("Kt", "Kr"), "glass2": (), "roughglass": ("Kt", "Kr"),
                 "carpaint": ("Kd",), "velvet": ("Kd",), "scatter": ("Kd",)}
TRANSLUCENT = {"glass": 0.35, "glass2": 0.35, "roughglass": 0.45, "null": 0.15}


def material_colour(material):
    """(rgb, opacity) for the preview: constant base colour, grey when textured."""
    if material is None:
        return DEFAULT_GREY, 1.0
    kind = material.type
    if kind == "mix":
        cols = [material_colour(m)[0] for m in material.submaterials.values() if m is not None]
        return (tuple(np.mean(cols, axis=0)) if cols else TEXTURED_GREY), 1.0
    if kind in ("metal", "glass2"):
        return (0.75, 0.75, 0.78) if kind == "metal" else (0.8, 0.9, 1.0), TRANSLUCENT.get(kind, 1.0)
    names = COLOUR_PARAMS.get(kind, ("Kd",))
    c = constant_color(material, names) if names else None
    if c is None:
        c = TEXTURED_GREY if any(n in material.params or n in material.textures for n in names) else DEFAULT_GREY
    c = np.clip(np.asarray(c, float), 0.0, 1.0) ** (1 / 2.2)  # linear -> display
    return tuple(c), TRANSLUCENT.get(kind, 1.0)


def _world_shapes(desc):
    """(shape, world_from_object, material) for world shapes and expanded instances."""
    for sh in desc.shapes:
        yield sh, sh.world_from_object, sh.material
    for inst in desc.instances:
        for sh in inst.object.shapes:
            mat = inst.material if inst.material is not None else sh.material
            yield sh, np.asarray(inst.world_from_instance) @ sh.world_from_object, mat


def tessellate_scene(desc, diagnostics=None):
    """[(positions (N,3) world float64, triangles (M,3), rgb, opacity, is_area_light)]."""
    from .geometry.shapes import build_shape, tessellate_part
    from .lxs.errors import Diagnostics

    diagnostics = diagnostics if diagnostics is not None else Diagnostics()
    out = []
    cache = {}  # instanced shapes are built once
    for sh, m, mat in _world_shapes(desc):
        key = id(sh)
        if key not in cache:
            cache[key] = build_shape(sh, desc.base_dir, diagnostics)
        for part in cache[key]:
            pos, tri = tessellate_part(part)
            p = np.asarray(pos, float) @ m[:3, :3].T + m[:3, 3]
            rgb, alpha = material_colour(mat)
            out.append((p, np.asarray(tri), rgb, alpha, sh.area_light is not None))
    return out


def _poly(pv, pos, tri):
    faces = np.hstack([np.full((len(tri), 1), 3), tri]).astype(np.int64).ravel()
    return pv.PolyData(pos, faces)


def _film_size(desc):
    xres, yres = 800, 600
    if desc.film is not None:
        xres = desc.film.params.find_int("xresolution", xres)
        yres = desc.film.params.find_int("yresolution", yres)
    return max(xres, 1), max(yres, 1)


def _screen_window(desc):
    """(x0, x1, y0, y1): `screenwindow`, else LuxRender's default (the shorter side spans [-1, 1])."""
    sw = desc.camera.params.find_floats("screenwindow") if desc.camera is not None else None
    if sw is not None and len(sw) == 4:
        return tuple(float(v) for v in sw)
    xres, yres = _film_size(desc)
    aspect = xres / yres
    return (-aspect, aspect, -1.0, 1.0) if aspect >= 1 else (-1.0, 1.0, -1.0 / aspect, 1.0 / aspect)


def camera_frustum(desc, depth):
    """(eye, 4 far corners, view dir, up, vertical fov degrees) from the Camera entity.

    Perspective: the screen window scaled by tan(fov/2) (fov spans the shorter side);
    orthographic: the screen window itself, at distance `depth` (vertical fov 0)."""
    m = desc.camera.world_from_camera if desc.camera is not None else np.eye(4)
    ortho = desc.camera is not None and desc.camera.type == "orthographic"
    fov = desc.camera.params.find_float("fov", 90.0) if desc.camera is not None else 90.0
    x0, x1, y0, y1 = _screen_window(desc)
    t = 1.0 if ortho else math.tan(math.radians(fov) / 2)
    corners_cam = np.array([[x0 * t, y0 * t, 1], [x1 * t, y0 * t, 1], [x1 * t, y1 * t, 1], [x0 * t, y1 * t, 1]])
    if ortho:
        corners_cam[:, 2] = depth  # the box keeps the window's size at every depth
    else:
        corners_cam *= depth
    eye = m[:3, 3]
    corners = corners_cam @ m[:3, :3].T + eye
    view = m[:3, :3] @ [0, 0, 1.0]
    up = m[:3, :3] @ [0, 1.0, 0]
    vfov = 0.0 if ortho else math.degrees(2 * math.atan(0.5 * (y1 - y0) * t))
    return eye, corners, view / np.linalg.norm(view), up / np.linalg.norm(up), vfov


def _frustum_segments(desc, depth):
    """Line segments of the camera frustum (orthographic: a box from the image plane)."""
    eye, corners, view, _, vfov = camera_frustum(desc, depth)
    near = corners - view * depth if vfov == 0.0 else [eye] * 4
    ring = [(corners[i], corners[(i + 1) % 4]) for i in range(4)]
    if vfov == 0.0:
        ring += [(near[i], near[(i + 1) % 4]) for i in range(4)]
    return [(near[i], corners[i]) for i in range(4)] + ring


def _add_helpers(pv, plotter, desc):
    """Portal shapes (cyan wireframe) and `Volume` regions (their p0-p1 boxes, outlined)."""
    from .geometry.shapes import build_shape, tessellate_part
    from .lxs.errors import Diagnostics

    for sh in desc.portals:
        for part in build_shape(sh, desc.base_dir, Diagnostics()):
            pos, tri = tessellate_part(part, 24, 12)
            m = sh.world_from_object
            mesh = _poly(pv, np.asarray(pos, float) @ m[:3, :3].T + m[:3, 3], np.asarray(tri))
            plotter.add_mesh(mesh, color="cyan", style="wireframe", opacity=0.6)
    for vol in desc.volumes:
        p0 = vol.params.find_point("p0", np.zeros(3))
        p1 = vol.params.find_point("p1", np.ones(3))
        box = pv.Box(bounds=(p0[0], p1[0], p0[1], p1[1], p0[2], p1[2]))
        m = np.asarray(vol.world_from_volume, float)
        plotter.add_mesh(box.transform(m, inplace=False), color="lightblue", style="wireframe", opacity=0.5)


def _add_lights(pv, plotter, desc, centre, size):
    for light in desc.lights:
        m = light.world_from_light
        ps = light.params
        if light.type in ("point", "goniometric"):
            # `from` is added in world space, ignoring the CTM's rotation and scale (LuxRender 0.8)
            p = m[:3, 3] + ps.find_point("from", np.zeros(3))
            plotter.add_mesh(pv.Sphere(radius=size, center=p), color=AREA_YELLOW, lighting=False)
        elif light.type in ("spot", "projection"):
            fr = m[:3, :3] @ ps.find_point("from", np.zeros(3)) + m[:3, 3]
            to = m[:3, :3] @ ps.find_point("to", np.array([0, 0, 1.0])) + m[:3, 3]
            d = to - fr
            ang = ps.find_float("coneangle", 30.0)
            h = 3 * size
            plotter.add_mesh(pv.Cone(center=fr + 0.5 * h * d / (np.linalg.norm(d) or 1), direction=-d,
                                     height=h, radius=h * math.tan(math.radians(min(ang, 80.0))), resolution=24),
                             color=AREA_YELLOW, lighting=False)
        elif light.type in ("distant", "sun", "sunsky"):
            if light.type == "distant":
                d = m[:3, :3] @ (ps.find_point("to", np.array([0, 0, 1.0])) - ps.find_point("from", np.zeros(3)))
            else:  # sundir points toward the sun; light travels the other way
                d = -(m[:3, :3] @ ps.find_vector("sundir", np.array([0, 0, 1.0])))
            d = d / (np.linalg.norm(d) or 1.0)
            start = centre - d * 8 * size
            plotter.add_mesh(pv.Arrow(start=start, direction=d, scale=6 * size), color=AREA_YELLOW,
                             lighting=False)


def _add_shapes(pv, plotter, desc):
    """Every shape, merged per colour; returns the scene's bounds (lo, hi)."""
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    groups = {}
    for pos, tri, rgb, alpha, area in tessellate_scene(desc):
        if len(pos) and np.all(np.abs(pos) < 1e5):  # the big 1.x `plane` would swamp the bounds
            lo, hi = np.minimum(lo, pos.min(0)), np.maximum(hi, pos.max(0))
        key = ("area", AREA_YELLOW, 1.0) if area else ("surf", rgb, alpha)
        groups.setdefault(key, []).append(_poly(pv, pos, tri))
    for (what, rgb, alpha), polys in groups.items():
        mesh = polys[0] if len(polys) == 1 else pv.merge(polys)
        if what == "area":  # emissive: unlit yellow
            plotter.add_mesh(mesh, color=rgb, ambient=1.0, diffuse=0.0, specular=0.0)
        else:  # smooth within 30 degrees: tessellated quadrics look round, boxes keep their edges
            plotter.add_mesh(mesh, color=rgb, opacity=alpha, smooth_shading=True, split_sharp_edges=True)
    return lo, hi


def _set_view(plotter, eye, view_dir, up, vfov, centre, diag, view):
    plotter.camera.up = tuple(up)
    plotter.camera.clipping_range = (1e-3 * diag, 100 * diag)
    if view == "camera":  # exactly what the scene camera frames (vertical angle, film aspect)
        plotter.camera.position = tuple(eye)
        plotter.camera.focal_point = tuple(eye + view_dir * max(float(np.dot(centre - eye, view_dir)), 1e-3 * diag))
        plotter.camera.view_angle = vfov
    else:  # from behind and above the scene camera: the frustum and what it sees
        reach = max(float(np.dot(centre - eye, view_dir)), 0.2 * diag)
        plotter.camera.position = tuple(eye - view_dir * 0.35 * diag + up * 0.2 * diag)
        plotter.camera.focal_point = tuple(eye + view_dir * reach)
        plotter.camera.view_angle = min(vfov * 1.2 + 15.0, 110.0)


def build_plotter(desc, off_screen=False, window_size=None, view="camera"):
    """A pyvista Plotter holding the preview (the caller shows or screenshots it).

    view="camera" looks through the scene camera; "overview" from behind it, frustum in sight."""
    import pyvista as pv

    if off_screen:
        pv.OFF_SCREEN = True
    xres, yres = _film_size(desc)
    if window_size is None:  # the film's aspect, 1024 pixels on the long side
        k = 1024 / max(xres, yres)
        window_size = (max(int(xres * k), 64), max(int(yres * k), 64))
    plotter = pv.Plotter(off_screen=off_screen, window_size=list(window_size))
    plotter.set_background("black")
    lo, hi = _add_shapes(pv, plotter, desc)
    if not np.all(np.isfinite(lo)):  # no geometry: size things around the camera
        eye = camera_frustum(desc, 1.0)[0]
        lo, hi = eye - 1, eye + 1
    centre = 0.5 * (lo + hi)
    diag = float(np.linalg.norm(hi - lo)) or 1.0
    _add_lights(pv, plotter, desc, centre, 0.02 * diag)
    _add_helpers(pv, plotter, desc)
    for a, b in _frustum_segments(desc, 0.15 * diag):
        plotter.add_mesh(pv.Line(a, b), color="white", line_width=2)
    eye, corners, view_dir, up, vfov = camera_frustum(desc, 0.15 * diag)
    if vfov == 0.0:  # orthographic: a parallel view of the screen window
        plotter.camera.parallel_projection = True
        plotter.camera.parallel_scale = 0.5 * float(np.linalg.norm(corners[3] - corners[0]))
        vfov = 30.0
    _set_view(plotter, eye, view_dir, up, vfov, centre, diag, view)
    return plotter


def show(description, screenshot=None, view="camera"):
    """Open the preview window, or write it to `screenshot` (PNG) offscreen; returns the path or None.

    view: "camera" (through the scene camera) or "overview" (from behind it, frustum visible)."""
    plotter = build_plotter(description, off_screen=screenshot is not None, view=view)
    if screenshot is not None:
        plotter.screenshot(str(screenshot))
        plotter.close()
        return str(screenshot)
    plotter.show()
    return None
