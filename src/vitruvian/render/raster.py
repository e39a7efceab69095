"""A small vectorised software rasteriser: pictures without a GPU, a display or OpenGL.

Triangles are bucketed by the size of their screen bounding box and rasterised a bucket at a
time with numpy (edge functions on every candidate pixel), depth-resolved by sorting, then
shaded per pixel (smooth normals, a key, fill and rim light, Blinn–Phong specular). The floor
grid is ray-cast analytically and receives a soft contact shadow. Styles: ``solid``,
``textured`` (procedural skin, :mod:`vitruvian.render.material`) and ``wireframe``
(hidden-line edges). Images are supersampled 2× and box-filtered.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from vitruvian.errors import InputError
from vitruvian.render.material import CLAY, SKIN, Material, skin_texture

View = Literal["front", "side", "top", "iso"]
Style = Literal["solid", "wireframe", "textured"]
VIEWS = ("front", "side", "top", "iso")
STYLES = ("solid", "wireframe", "textured")

# Camera directions (from the target towards the camera), world frame (x anterior, z up).
_VIEW_DIRECTIONS = {
    "front": (1.0, -0.18, 0.10),
    "side": (0.0, -1.0, 0.08),
    "top": (0.35, -0.25, 1.0),
    "iso": (1.0, -0.85, 0.55),
}


@dataclass
class SceneMesh:
    """A triangle mesh to draw: vertices (n, 3) [m], faces (m, 3), optional per-vertex data."""

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None = None
    colors: np.ndarray | None = None         # (n, 3) sRGB 0–1
    color: tuple[float, float, float] = (0.8, 0.8, 0.8)
    specular: float = 0.1
    wire: bool = True                        # draw its edges in the wireframe style
    opacity: float = 1.0


@dataclass
class Camera:
    eye: np.ndarray
    target: np.ndarray
    up: np.ndarray
    fov_deg: float = 28.0

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        f = self.target - self.eye
        f = f / np.linalg.norm(f)
        r = np.cross(f, self.up)
        r = r / np.linalg.norm(r)
        u = np.cross(r, f)
        return r, u, f


def fit_camera(lo: np.ndarray, hi: np.ndarray, view: str, aspect: float,
               fov_deg: float = 28.0) -> Camera:
    """A camera on ``view``'s direction that frames the box ``lo``–``hi`` [m]."""
    if view not in _VIEW_DIRECTIONS:
        raise InputError(f"view {view!r} is not known; choose one of {', '.join(VIEWS)}.")
    d = np.asarray(_VIEW_DIRECTIONS[view], float)
    d = d / np.linalg.norm(d)
    centre = 0.5 * (lo + hi)
    up = np.array([0.0, 0.0, 1.0]) if view != "top" else np.array([1.0, 0.0, 0.0])
    cam = Camera(centre + d, centre, up, fov_deg)
    r, u, f = cam.basis()
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])]) - centre
    t = math.tan(math.radians(fov_deg) / 2)
    need = 0.0
    for c in corners:
        depth_off = -(c @ f)             # positive when the corner is nearer the camera
        half_w = abs(c @ r) / (t * aspect)
        half_h = abs(c @ u) / t
        need = max(need, max(half_w, half_h) * 1.08 + depth_off)
    return Camera(centre + d * need, centre, up, fov_deg)


def _project(cam: Camera, pts: np.ndarray, width: int, height: int):
    r, u, f = cam.basis()
    rel = pts - cam.eye
    z = rel @ f
    t = math.tan(math.radians(cam.fov_deg) / 2)
    focal = (height / 2) / t
    zc = np.maximum(z, 1e-6)
    x = width / 2 + focal * (rel @ r) / zc
    y = height / 2 - focal * (rel @ u) / zc
    return np.column_stack([x, y]), z


def _rasterise(xy: np.ndarray, depth: np.ndarray, faces: np.ndarray, width: int, height: int,
               cull_back: bool = True):
    """Fragments of all triangles: (pixel index, depth, face index, barycentrics (k, 3))."""
    p0, p1, p2 = xy[faces[:, 0]], xy[faces[:, 1]], xy[faces[:, 2]]
    area = ((p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1])
            - (p1[:, 1] - p0[:, 1]) * (p2[:, 0] - p0[:, 0]))
    # Screen y points down, so front faces (counter-clockwise in the world) have area < 0.
    front = area < -1e-12 if cull_back else np.abs(area) > 1e-12
    zf = depth[faces]
    ok = front & np.all(zf > 1e-4, axis=1)
    idx: np.ndarray = np.nonzero(ok)[0]
    xs = np.stack([p0[idx, 0], p1[idx, 0], p2[idx, 0]], 1)
    ys = np.stack([p0[idx, 1], p1[idx, 1], p2[idx, 1]], 1)
    x0 = np.clip(np.floor(xs.min(1)).astype(int), 0, width - 1)
    x1 = np.clip(np.ceil(xs.max(1)).astype(int), 0, width - 1)
    y0 = np.clip(np.floor(ys.min(1)).astype(int), 0, height - 1)
    y1 = np.clip(np.ceil(ys.max(1)).astype(int), 0, height - 1)
    visible = (xs.max(1) >= 0) & (xs.min(1) < width) & (ys.max(1) >= 0) & (ys.min(1) < height)
    idx, x0, x1, y0, y1 = idx[visible], x0[visible], x1[visible], y0[visible], y1[visible]
    size = np.maximum(x1 - x0 + 1, y1 - y0 + 1)
    out_pix, out_z, out_f, out_b = [], [], [], []
    s = 1
    while len(idx):
        s *= 2
        sel = size <= s
        if not sel.any():
            continue
        fi = idx[sel]
        bx, by = x0[sel], y0[sel]
        idx, x0, x1, y0, y1, size = (a[~sel] for a in (idx, x0, x1, y0, y1, size))
        off = np.arange(s)
        grid_x, grid_y = np.meshgrid(off, off, indexing="xy")
        ox, oy = grid_x.ravel(), grid_y.ravel()
        chunk = max(1, 4_000_000 // (s * s))
        for c in range(0, len(fi), chunk):
            f = fi[c:c + chunk]
            px = bx[c:c + chunk, None] + ox[None, :]
            py = by[c:c + chunk, None] + oy[None, :]
            cx, cy = px + 0.5, py + 0.5
            a, b, cc = xy[faces[f, 0]], xy[faces[f, 1]], xy[faces[f, 2]]
            ar = area[f][:, None]
            w0 = ((b[:, 0, None] - cx) * (cc[:, 1, None] - cy)
                  - (b[:, 1, None] - cy) * (cc[:, 0, None] - cx)) / ar
            w1 = ((cc[:, 0, None] - cx) * (a[:, 1, None] - cy)
                  - (cc[:, 1, None] - cy) * (a[:, 0, None] - cx)) / ar
            w2 = 1.0 - w0 - w1
            inside = (w0 >= -1e-7) & (w1 >= -1e-7) & (w2 >= -1e-7) & (px < width) & (py < height)
            r, k = np.nonzero(inside)
            if len(r) == 0:
                continue
            bw = np.stack([w0[r, k], w1[r, k], w2[r, k]], 1)
            # perspective-correct barycentrics
            inv = 1.0 / zf[f[r]]
            bp = bw * inv
            bp /= bp.sum(1, keepdims=True)
            zz = (bp * zf[f[r]]).sum(1)
            out_pix.append(py[r, k] * width + px[r, k])
            out_z.append(zz)
            out_f.append(f[r])
            out_b.append(np.column_stack([bp, bw]))
    if not out_pix:
        return (np.zeros(0, int), np.zeros(0), np.zeros(0, int), np.zeros((0, 6)))
    return (np.concatenate(out_pix), np.concatenate(out_z), np.concatenate(out_f),
            np.concatenate(out_b))


def _resolve(pix, z, *rest):
    order = np.lexsort((z, pix))
    pix = pix[order]
    first = np.ones(len(pix), bool)
    first[1:] = pix[1:] != pix[:-1]
    keep = order[first]
    return (pix[first], z[keep], *(a[keep] for a in rest))


def _srgb_to_linear(c):
    c = np.asarray(c, float)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _linear_to_srgb(c):
    c = np.clip(c, 0, 1)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals (n, 3)."""
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    fn = np.cross(b - a, c - a)
    n = np.zeros_like(vertices)
    for i in range(3):
        np.add.at(n, faces[:, i], fn)
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.maximum(norm, 1e-20)


@dataclass
class Picture:
    """An rendered image: ``pixels`` (height, width, 3) uint8 sRGB."""

    pixels: np.ndarray
    meta: dict = field(default_factory=dict)

    def save(self, path: str | Path) -> Path:
        return write_png(path, self.pixels)


def write_png(path: str | Path, pixels: np.ndarray) -> Path:
    """Write an (h, w, 3|4) uint8 array as PNG (zlib only, no imaging library); parent
    folders are created. The file appears whole or not at all: it is written beside ``path``
    and renamed over it (an interrupted write never leaves half a picture)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = png_bytes(pixels)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp",
                                         dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise
    return path


def png_bytes(pixels: np.ndarray) -> bytes:
    """The PNG file (bytes) of an (h, w, 3|4) uint8 array: 8-bit RGB or RGBA, one IDAT chunk."""
    img = np.ascontiguousarray(pixels, dtype=np.uint8)
    h, w, ch = img.shape
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        body = tag + data
        return (len(data).to_bytes(4, "big") + body
                + (zlib.crc32(body) & 0xFFFFFFFF).to_bytes(4, "big"))

    color_type = 2 if ch == 3 else 6
    header = (w.to_bytes(4, "big") + h.to_bytes(4, "big") + bytes([8, color_type, 0, 0, 0]))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def render_meshes(meshes: list[SceneMesh], *, view: str = "front", style: str = "solid",
                  width: int = 1280, height: int = 720, floor: bool = True,
                  supersample: int = 2, frame_box: tuple[np.ndarray, np.ndarray] | None = None,
                  background: tuple[float, float, float] = (0.97, 0.97, 0.98)) -> Picture:
    """Render ``meshes`` (world frame, z up) to a :class:`Picture`.

    Args:
        meshes: What to draw; the first is taken as the body (it casts the floor shadow).
        view: ``front``, ``side``, ``top`` or ``iso``.
        style: ``solid``, ``wireframe`` or ``textured`` (textured needs per-vertex colours).
        width, height: Output size [px].
        floor: Draw the floor grid (z = 0) with a contact shadow.
        supersample: Supersampling factor per axis (1 = none).
        frame_box: Box (lo, hi) [m] to frame; default the bounding box of all meshes.
    """
    if style not in STYLES:
        raise InputError(f"style {style!r} is not known; choose one of {', '.join(STYLES)}.")
    if width < 16 or height < 16:
        raise InputError(f"picture size {width}×{height} px is too small; use at least 16×16.")
    W, Hh = width * supersample, height * supersample
    if frame_box is None:
        lo = np.min([m.vertices.min(0) for m in meshes], 0)
        hi = np.max([m.vertices.max(0) for m in meshes], 0)
    else:
        lo, hi = (np.asarray(v, float) for v in frame_box)
    cam = fit_camera(lo, hi, view, W / Hh)

    # ---------------------------------------------------------------- rasterise all meshes
    all_v, all_f, offs = [], [], 0
    owners = []
    for k, m in enumerate(meshes):
        all_v.append(m.vertices)
        all_f.append(m.faces + offs)
        owners.append(np.full(len(m.faces), k))
        offs += len(m.vertices)
    V = np.concatenate(all_v)
    F = np.concatenate(all_f)
    owner = np.concatenate(owners)
    xy, z = _project(cam, V, W, Hh)
    pix, zz, fid, bary = _resolve(*_rasterise(xy, z, F, W, Hh))

    # ---------------------------------------------------------------- per-pixel attributes
    normals = []
    for m in meshes:
        normals.append(m.normals if m.normals is not None else vertex_normals(m.vertices, m.faces))
    N = np.concatenate(normals)
    colors = []
    for m in meshes:
        if style == "textured" and m.colors is not None:
            colors.append(np.asarray(m.colors, float))
        else:
            colors.append(np.broadcast_to(np.asarray(m.color, float), (len(m.vertices), 3)))
    C = _srgb_to_linear(np.concatenate(colors))
    tri = F[fid]
    bp = bary[:, :3]
    n = np.einsum("ki,kij->kj", bp, N[tri])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    pos = np.einsum("ki,kij->kj", bp, V[tri])
    albedo = np.einsum("ki,kij->kj", bp, C[tri])
    spec_strength = np.array([m.specular for m in meshes])[owner[fid]]
    view_dir = cam.eye[None, :] - pos
    view_dir /= np.linalg.norm(view_dir, axis=1, keepdims=True)
    # Two-sided for open meshes: face the viewer.
    flip = np.einsum("ij,ij->i", n, view_dir) < 0
    n[flip] *= -1

    bg_lin = _srgb_to_linear(background)
    img = np.empty((Hh * W, 3))
    img[:] = bg_lin

    if style == "wireframe":
        surface = np.full((len(pix), 3), _srgb_to_linear((0.985, 0.985, 0.99)))
        lam = np.clip(0.55 + 0.45 * np.einsum("ij,ij->i", n, view_dir), 0, 1)
        surface = surface * (0.85 + 0.15 * lam[:, None])
        # Distance of the pixel to the triangle's edges, in pixels (screen barycentrics).
        sxy = xy[tri]                                        # (k, 3, 2)
        e = [sxy[:, 2] - sxy[:, 1], sxy[:, 0] - sxy[:, 2], sxy[:, 1] - sxy[:, 0]]
        area2 = np.abs(e[2][:, 0] * (-e[1][:, 1]) - e[2][:, 1] * (-e[1][:, 0]))
        dist = np.stack([bary[:, 3 + i] * area2 / np.maximum(np.linalg.norm(e[i], axis=1),
                                                              1e-9) for i in range(3)], 1)
        wire_on = np.array([m.wire for m in meshes])[owner[fid]]
        d = dist.min(1)
        width_px = 0.25 * supersample
        ink = 0.75 * np.clip(1.0 - (d - width_px) / (0.6 * supersample), 0, 1) * wire_on
        line = _srgb_to_linear((0.16, 0.24, 0.40))
        obj_col = albedo
        base = np.where(np.array([m.wire for m in meshes])[owner[fid]][:, None], surface,
                        obj_col * (0.55 + 0.45 * lam[:, None]))
        shaded = base * (1 - ink[:, None]) + line[None, :] * ink[:, None]
    else:
        lights = [  # direction towards the light (world), linear intensity
            (np.array([0.65, -0.55, 0.75]), 2.3),
            (np.array([-0.3, 0.8, 0.35]), 0.55),
            (np.array([-0.8, 0.0, 0.6]), 0.65),
        ]
        diffuse = np.zeros(len(pix))
        spec = np.zeros(len(pix))
        for L, intensity in lights:
            L = L / np.linalg.norm(L)
            ndl = np.einsum("ij,j->i", n, L)
            # wrapped diffuse: softer terminator, like subsurface scattering of skin
            diffuse += intensity * np.clip((ndl + 0.25) / 1.25, 0, 1) / math.pi
            h = L[None, :] + view_dir
            h /= np.linalg.norm(h, axis=1, keepdims=True)
            spec += intensity * np.clip(np.einsum("ij,ij->i", n, h), 0, 1) ** 40 * (ndl > 0)
        sky = 0.5 + 0.5 * n[:, 2]
        ambient = 0.20 * (0.6 + 0.4 * sky)
        rim = 0.25 * (1 - np.clip(np.einsum("ij,ij->i", n, view_dir), 0, 1)) ** 3
        shaded = albedo * (ambient + diffuse)[:, None] * 1.0 + (spec * spec_strength)[:, None]
        shaded += rim[:, None] * np.array([0.9, 0.92, 1.0])[None, :] * 0.5
        # cheap cavity darkening from the normal's change between vertices (creases)
    opacity = np.array([m.opacity for m in meshes])[owner[fid]]
    img[pix] = img[pix] * (1 - opacity[:, None]) + shaded * opacity[:, None]
    covered = np.zeros(Hh * W, bool)
    covered[pix] = True
    depth_buf = np.full(Hh * W, np.inf)
    depth_buf[pix] = zz

    # ---------------------------------------------------------------- floor grid + shadow
    if floor:
        img = _floor(img, depth_buf, cam, W, Hh, meshes[0], lo, hi, style, supersample, bg_lin)

    out = img.reshape(Hh, W, 3)
    if supersample > 1:
        out = out.reshape(height, supersample, width, supersample, 3).mean(axis=(1, 3))
    out = _linear_to_srgb(out)
    return Picture((out * 255 + 0.5).astype(np.uint8),
                   {"view": view, "style": style, "width": width, "height": height})


def _floor(img, depth_buf, cam, W, Hh, body, lo, hi, style, ss, bg_lin):
    """Composite the floor grid (z = 0), ray-cast at the output resolution and upsampled."""
    r, u, f = cam.basis()
    if cam.eye[2] <= 0:
        return img
    w, h = W // ss, Hh // ss
    t = math.tan(math.radians(cam.fov_deg) / 2)
    focal = (h / 2) / t
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float32)
    dx = ((xs.ravel() + 0.5 - w / 2) / focal).astype(np.float32)
    dy = ((ys.ravel() + 0.5 - h / 2) / focal).astype(np.float32)
    dz = f[2] + dx * r[2] - dy * u[2]
    hit = dz < -1e-6
    idx = np.nonzero(hit)[0]
    dx, dy, dz = dx[idx], dy[idx], dz[idx]
    tt = -cam.eye[2] / dz
    Px = cam.eye[0] + tt * (f[0] + dx * r[0] - dy * u[0])
    Py = cam.eye[1] + tt * (f[1] + dx * r[1] - dy * u[1])
    depth = tt                                   # along f: |f| = 1 and the ray is f + ...
    extent = max(hi[0] - lo[0], hi[1] - lo[1], 1.0) * 0.9 + 0.6
    centre = 0.5 * (lo + hi)
    rad = np.hypot(Px - centre[0], Py - centre[1])
    fade = np.clip(1.0 - (rad - extent * 0.6) / (extent * 0.5), 0, 1)
    keep = fade > 0
    idx, Px, Py, depth, fade, tt = idx[keep], Px[keep], Py[keep], depth[keep], fade[keep], tt[keep]
    pix_size = tt / focal * np.sqrt(1 + dx[keep] ** 2 + dy[keep] ** 2)

    def lines(spacing, weight):
        gx = np.abs((Px / spacing + 0.5) % 1.0 - 0.5) * spacing
        gy = np.abs((Py / spacing + 0.5) % 1.0 - 0.5) * spacing
        d = np.minimum(gx, gy)
        return weight * np.clip(1.0 - d / (pix_size * 0.9 + 1e-4), 0, 1)

    ink = np.maximum(lines(0.1, 0.25), lines(0.5, 0.55))
    floor_col = _srgb_to_linear((0.93, 0.93, 0.94))
    line_col = _srgb_to_linear((0.55, 0.60, 0.68))
    col = floor_col[None, :] * (1 - ink[:, None]) + line_col[None, :] * ink[:, None]
    shadow = _contact_shadow(body.vertices, np.column_stack([Px, Py]))
    col = col * (1 - 0.45 * shadow[:, None])
    # Upsample to the supersampled buffer and composite where the floor is nearer.
    fy, fx = np.divmod(idx, w)
    sub = np.arange(ss)
    big_y = (fy[:, None, None] * ss + sub[None, :, None]).repeat(ss, 2).reshape(len(idx), -1)
    big_x = (fx[:, None, None] * ss + sub[None, None, :]).repeat(ss, 1).reshape(len(idx), -1)
    big = (big_y * W + big_x)
    vis = depth[:, None] < depth_buf[big]
    rows, cols = np.nonzero(vis)
    target = big[rows, cols]
    a = fade[rows][:, None]
    img[target] = img[target] * (1 - a) + col[rows] * a
    return img


def _contact_shadow(vertices: np.ndarray, floor_points: np.ndarray) -> np.ndarray:
    """Ambient-occlusion-like darkening (0–1) on the floor under the body.

    Sampled on a 1 cm grid under the body's low vertices, then looked up bilinearly.
    """
    from scipy.ndimage import map_coordinates
    from scipy.spatial import cKDTree

    low = vertices[vertices[:, 2] < 0.6]
    if len(low) == 0 or len(floor_points) == 0:
        return np.zeros(len(floor_points))
    sub = low[:: max(1, len(low) // 3000)]
    tree = cKDTree(sub[:, :2])
    radius, cell = 0.12, 0.01
    g_lo = sub[:, :2].min(0) - radius
    g_hi = sub[:, :2].max(0) + radius
    nx, ny = (np.ceil((g_hi - g_lo) / cell).astype(int) + 1)
    gx, gy = np.meshgrid(g_lo[0] + cell * np.arange(nx), g_lo[1] + cell * np.arange(ny),
                         indexing="ij")
    d, i = tree.query(np.column_stack([gx.ravel(), gy.ravel()]), k=12,
                      distance_upper_bound=radius)
    ok = np.isfinite(d)
    hgt = np.where(ok, sub[np.minimum(i, len(sub) - 1), 2], 1.0)
    occ = np.where(ok, (1 - np.minimum(d, radius) / radius) ** 2 * np.exp(-hgt / 0.12), 0.0)
    grid = np.clip(occ.sum(1) / 4.0, 0, 1).reshape(nx, ny)
    coords = np.vstack([(floor_points[:, 0] - g_lo[0]) / cell,
                        (floor_points[:, 1] - g_lo[1]) / cell])
    return map_coordinates(grid, coords, order=1, mode="constant", cval=0.0)


def skin_scene_mesh(vertices: np.ndarray, faces: np.ndarray, rest_vertices: np.ndarray,
                    style: str, material: Material | None = None) -> SceneMesh:
    """The body as a :class:`SceneMesh` in the given style."""
    mat = material or (SKIN if style == "textured" else CLAY)
    colors = skin_texture(rest_vertices, mat) if style == "textured" else None
    return SceneMesh(vertices, faces, vertex_normals(vertices, faces), colors,
                     mat.base_color, mat.specular, True)
