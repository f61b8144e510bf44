#!/usr/bin/python3
"""Helper of bench/peers.sh: the level-floor shadow of shared/shadow-model.md as a 3 x 3 homography,
and the agreement checks between kage's output and a peer's.

  peers_homography.py setup W H ALPHA.exr      ground row, light and camera, and the homography in the
                                               forms oiiotool, ImageMagick and G'MIC take (shell lines)
  peers_homography.py shadow KAGE.exr PEER.exr OPACITY   IoU of the shadow masks and mean |diff| of coverage
  peers_homography.py image KAGE.exr PEER.exr  mean and max |diff| of two RGB(A) images
  peers_homography.py kernel SIGMA H.exr V.exr  a Gaussian kernel for oiiotool --convolve (prints its radius)

Images are read and written with OpenImageIO's Python module (Debian python3-openimageio) and numpy.

The homography. Image point (u, v) of the layer (pixel centres at i + 0.5) lies at world
Q = (u - W/2, H/2 - v, 0). The point light L casts Q onto the level ground y = y_g (declination 90)
at G = L + t (Q - L), t = (y_g - L.y) / (Q.y - L.y); homogeneously (Q.y - L.y) G = (Q.y - L.y) L +
(y_g - L.y)(Q - L), linear in (Q.x, Q.y, 1). The camera C = (0, c_y, D) maps G to u' = W/2 +
D G.x / (D - G.z), v' = H/2 - (c_y + D (G.y - c_y) / (D - G.z)), linear in homogeneous G. The product
maps (u, v, 1) to (u', v', 1) up to scale: the shadow is the simplified alpha warped by it, exactly,
for every output pixel whose source point Q lies strictly between its ground point G and L. With the
light above the top of the frame every other output pixel (above the horizon, or in front of the
layer) maps to a Q above the frame, where the alpha is 0, so a plain warp with zeros outside agrees.
"""
import sys

import numpy as np
import OpenImageIO as oiio


def read_image(path):
    """Any image OpenImageIO reads, as float H x W x C (alpha as stored: PNG colour is premultiplied on read)."""
    buf = oiio.ImageBuf(path)
    pixels = buf.get_pixels(oiio.FLOAT)
    if buf.has_error or pixels is None:
        sys.exit(f"peers_homography: cannot read {path}: {buf.geterror()}")
    return pixels.reshape(buf.spec().height, buf.spec().width, -1).astype(np.float64)


def write_kernel(path, k):
    spec = oiio.ImageSpec(k.shape[1], k.shape[0], 1, oiio.FLOAT)
    # centred on the origin, as oiiotool --convolve expects of a kernel image
    spec.x, spec.y = -(k.shape[1] // 2), -(k.shape[0] // 2)
    spec.full_x, spec.full_y, spec.full_width, spec.full_height = spec.x, spec.y, spec.width, spec.height
    out = oiio.ImageOutput.create(path)
    pixels = np.ascontiguousarray(k.reshape(k.shape[0], k.shape[1], 1), dtype=np.float32)
    if not out or not out.open(path, spec) or not out.write_image(pixels):
        sys.exit(f"peers_homography: cannot write {path}: {oiio.geterror()}")
    out.close()


def homography(W, H, ground_row, light, D, horizon_row):
    """3 x 3 H with (u', v', 1) ~ H (u, v, 1): layer image point to shadow output point."""
    yg = H / 2 - ground_row
    cy = H / 2 - horizon_row
    L = np.asarray(light, dtype=np.float64)
    # image (u, v, 1) -> world layer (Qx, Qy, 1)
    img2world = np.array([[1, 0, -W / 2], [0, -1, H / 2], [0, 0, 1]], dtype=np.float64)
    # (Qx, Qy, 1) -> homogeneous ground point (Gx, Gy, Gz, w), w = Qy - Ly
    #   G w = L (Qy - Ly) + (yg - Ly)(Q - L), Q = (Qx, Qy, 0)
    k = yg - L[1]
    cast = np.array([
        [k, L[0], -L[0] * L[1] - k * L[0]],
        [0, L[1] + k, -L[1] * L[1] - k * L[1]],
        [0, L[2], -L[2] * L[1] - k * L[2]],
        [0, 1, -L[1]],
    ], dtype=np.float64)
    # homogeneous (Gx, Gy, Gz, w) -> (u' s, v' s, s), s = D w - Gz
    camera = np.array([
        [D, 0, -W / 2, W / 2 * D],
        [0, -D, -(H / 2 - cy), (H / 2 - cy) * D + D * cy],
        [0, 0, -1, D],
    ], dtype=np.float64)
    M = camera @ cast @ img2world
    return M / M[2, 2]


def apply(M, u, v):
    p = M @ np.array([u, v, 1.0])
    return p[0] / p[2], p[1] / p[2]


def setup(W, H, alpha_file):
    a = read_image(alpha_file)[..., -1]
    rows = np.nonzero((a >= 0.5).any(axis=1))[0]
    ground_row = int(rows.max()) + 1  # the model's "auto" ground row of this frame, made explicit
    D = 3.0 * H  # the model's default camera distance, made explicit
    horizon_row = 0.25 * H  # a camera a little above the default one, so the floor shows more depth
    # a point light front left, well above the top of the frame (see the docstring): for the walk of
    # make_character the shadow falls behind and to the right and stays inside the frame in every frame
    light = (-0.2 * H, 1.2 * H, 1.2 * H)
    M = homography(W, H, ground_row, light, D, horizon_row)
    Minv = np.linalg.inv(M)
    Minv /= Minv[2, 2]
    # four layer points around the character and their images, for ImageMagick's Perspective
    cols = np.nonzero((a >= 0.5).any(axis=0))[0]
    top = rows.min()
    src = [(cols.min(), top), (cols.max() + 1, top), (cols.max() + 1, ground_row), (cols.min(), ground_row)]
    pairs = []
    for u, v in src:
        x, y = apply(M, float(u), float(v))
        pairs.append(f"{u:.6f},{v:.6f} {x:.6f},{y:.6f}")
    # where the shadow of the character's box lands: it must stay inside the frame (no overscan in peers)
    xs, ys = zip(*(apply(M, float(u), float(v)) for u, v in src))
    fmt = lambda m: ",".join(f"{x:.10g}" for x in m.flatten())
    print(f"ground_row={ground_row}")
    print(f"camera_distance={D:.6g}")
    print(f"horizon_row={horizon_row:.6g}")
    print(f"light_position='[{light[0]:.6g}, {light[1]:.6g}, {light[2]:.6g}]'")
    # oiiotool --warp takes the forward matrix in row-vector form (p' = p M): the transpose
    print(f"oiio_warp='{fmt(M.T)}'")
    # ImageMagick -distort Perspective: four source,dest pairs in image coordinates (centres at +0.5)
    print(f"im_points='{' '.join(pairs)}'")
    # G'MIC: backward-absolute warp field, from pixel indices x, y (centres at x + 0.5)
    h = Minv
    den = f"({h[2,0]:.12g}*(x+0.5)+{h[2,1]:.12g}*(y+0.5)+{h[2,2]:.12g})"
    gx = f"({h[0,0]:.12g}*(x+0.5)+{h[0,1]:.12g}*(y+0.5)+{h[0,2]:.12g})/{den}-0.5"
    gy = f"({h[1,0]:.12g}*(x+0.5)+{h[1,1]:.12g}*(y+0.5)+{h[1,2]:.12g})/{den}-0.5"
    print(f"gmic_field='c==0?{gx}:{gy}'")
    print(f"homography='{fmt(M)}'")
    print(f"shadow_box='x {min(xs):.0f}..{max(xs):.0f}, y {min(ys):.0f}..{max(ys):.0f} (frame {W}x{H})'")


def kernel(sigma, out_h, out_v):
    """A sampled, normalised Gaussian of sigma, truncated at ceil(4 sigma), as N x 1 and 1 x N float EXRs."""
    r = int(np.ceil(4 * sigma))
    x = np.arange(-r, r + 1, dtype=np.float64)
    g = np.exp(-x * x / (2 * sigma * sigma))
    g /= g.sum()
    write_kernel(out_h, g[None, :])
    write_kernel(out_v, g[:, None])
    print(r)


def shadow(kage_file, peer_file, opacity):
    k = read_image(kage_file)[..., -1] / opacity  # coverage s = shadow alpha / opacity
    p = read_image(peer_file)[..., -1] / opacity
    km, pm = k >= 0.5, p >= 0.5
    union = km | pm
    iou = (km & pm).sum() / max(union.sum(), 1)
    mad = np.abs(k - p)[union].mean() if union.any() else 0.0
    print(f"{iou:.4f} {mad:.4f} {np.abs(k - p).max():.4f}")


def image(kage_file, peer_file):
    k = read_image(kage_file)
    p = read_image(peer_file)
    n = min(k.shape[2], p.shape[2], 3)
    d = np.abs(k[..., :n] - p[..., :n])
    print(f"{d.mean():.5f} {d.max():.4f}")


if __name__ == "__main__":
    cmd, args = sys.argv[1], sys.argv[2:]
    if cmd == "setup":
        setup(int(args[0]), int(args[1]), args[2])
    elif cmd == "kernel":
        kernel(float(args[0]), args[1], args[2])
    elif cmd == "shadow":
        shadow(args[0], args[1], float(args[2]))
    elif cmd == "image":
        image(args[0], args[1])
    else:
        sys.exit(f"unknown command {cmd}")
