# A result CSV (radfmm solve --out) -> the patches as a camera sees them, for
# the scene pictures: depth, x, y (normalised image coordinates, the field of
# view spanning [-1, 1] vertically), the diameter of a disc of the patch's
# projected area in the same units, colour (0xRRGGBB). Patches
# behind the camera or facing away from it are left out; sorted far to near
# (by build.sh), nearer points paint over farther ones.
#
# -v pos, at, up: "x,y,z" of the camera position, the point it looks at, its
# up vector; -v fov: vertical field of view in degrees. The colour is the
# radiosity clamped to [0, 1], as the seed displays it (no tone mapping).
function norm3(a,   l) { l = sqrt(a[1] * a[1] + a[2] * a[2] + a[3] * a[3]); a[1] /= l; a[2] /= l; a[3] /= l }
function chan(x) { x = x < 0 ? 0 : x > 1 ? 1 : x; return int(255 * x + 0.5) }
BEGIN {
  split(pos, p, ","); split(at, t, ","); split(up, u0, ",")
  for (i = 1; i <= 3; i++) f[i] = t[i] - p[i]
  norm3(f)
  # right = forward x up, then the true up = right x forward
  r[1] = f[2] * u0[3] - f[3] * u0[2]; r[2] = f[3] * u0[1] - f[1] * u0[3]; r[3] = f[1] * u0[2] - f[2] * u0[1]
  norm3(r)
  u[1] = r[2] * f[3] - r[3] * f[2]; u[2] = r[3] * f[1] - r[1] * f[3]; u[3] = r[1] * f[2] - r[2] * f[1]
  scale = 1 / (sin(fov * 3.14159265358979 / 360) / cos(fov * 3.14159265358979 / 360))
}
{
  d[1] = v("cx") - p[1]; d[2] = v("cy") - p[2]; d[3] = v("cz") - p[3]
  depth = d[1] * f[1] + d[2] * f[2] + d[3] * f[3]
  if (depth <= 0) next
  # Back faces: the front normal must point towards the camera
  if (v("nx") * d[1] + v("ny") * d[2] + v("nz") * d[3] >= 0) next
  x = scale * (d[1] * r[1] + d[2] * r[2] + d[3] * r[3]) / depth
  y = scale * (d[1] * u[1] + d[2] * u[2] + d[3] * u[3]) / depth
  # The width of a disc of the patch's projected area
  cosv = -(v("nx") * d[1] + v("ny") * d[2] + v("nz") * d[3]) / sqrt(d[1] * d[1] + d[2] * d[2] + d[3] * d[3])
  size = scale * sqrt(4 / 3.14159265358979 * v("area") * cosv) / depth
  printf "%.6g %.6g %.6g %.4g %d\n", depth, x, y, size, chan(v("r_r")) * 65536 + chan(v("r_g")) * 256 + chan(v("r_b"))
}
