/* core/camera.c -- pinhole camera intrinsics, lens distortion, rays and projection (docs/conventions.md,
 * "Cameras" and "Lens distortion"). */
#include <math.h>
#include <stdint.h>

#include "ltcir/camera.h"
#include "vec.h"

static int present(float v)
{
    return v > 0.0f && v - v == 0.0f; /* positive and finite */
}

ltc_status ltc_camera_intrinsics(ltc_camera *cam, uint32_t width, uint32_t height, float camera_angle_x,
                                 float fl_x, float fl_y, float cx, float cy, ltc_error *err)
{
    if (!cam)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "camera: NULL");
    if (width == 0 || height == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "camera: zero image size %lux%lu", (unsigned long)width, (unsigned long)height);
    cam->width = width;
    cam->height = height;
    if (present(fl_x)) {
        cam->fx = fl_x;
        cam->camera_angle_x = 2.0f * atanf(0.5f * (float)width / fl_x);
    } else {
        if (!(camera_angle_x > 0.0f && camera_angle_x < 3.14159265f))
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "camera: camera_angle_x %g outside (0, pi)",
                                 (double)camera_angle_x);
        cam->fx = 0.5f * (float)width / tanf(0.5f * camera_angle_x);
        cam->camera_angle_x = camera_angle_x;
    }
    cam->fy = present(fl_y) ? fl_y : cam->fx;
    cam->cx = present(cx) ? cx : 0.5f * (float)width;
    cam->cy = present(cy) ? cy : 0.5f * (float)height;
    cam->distortion[0] = cam->distortion[1] = cam->distortion[2] = cam->distortion[3] = 0.0f;
    return LTC_OK;
}

static int distorted(const ltc_camera *cam)
{
    const float *k = cam->distortion;
    return k[0] != 0.0f || k[1] != 0.0f || k[2] != 0.0f || k[3] != 0.0f;
}

/* (u, v) -> D(u, v) (camera.h), and with J its Jacobian [[du'/du, du'/dv], [dv'/du, dv'/dv]] */
static void distort_uv(const float k[4], float u, float v, float *ud, float *vd, float J[4])
{
    float uu = u * u, vv = v * v, uv = u * v, r2 = uu + vv;
    float s = r2 * (k[0] + k[1] * r2);
    *ud = u + u * s + 2.0f * k[2] * uv + k[3] * (r2 + 2.0f * uu);
    *vd = v + v * s + 2.0f * k[3] * uv + k[2] * (r2 + 2.0f * vv);
    if (J) {
        float ds = 2.0f * (k[0] + 2.0f * k[1] * r2); /* d s / d r2 times 2: ds/du = u ds, ds/dv = v ds */
        J[0] = 1.0f + s + uu * ds + 2.0f * k[2] * v + 6.0f * k[3] * u;
        J[1] = uv * ds + 2.0f * k[2] * u + 2.0f * k[3] * v;
        J[2] = uv * ds + 2.0f * k[3] * v + 2.0f * k[2] * u;
        J[3] = 1.0f + s + vv * ds + 2.0f * k[3] * u + 6.0f * k[2] * v;
    }
}

void ltc_camera_distort(const ltc_camera *cam, float u, float v, float *x, float *y)
{
    float ud = u, vd = v;
    if (distorted(cam))
        distort_uv(cam->distortion, u, v, &ud, &vd, NULL);
    *x = cam->fx * ud + cam->cx;
    *y = cam->fy * vd + cam->cy;
}

int ltc_camera_undistort(const ltc_camera *cam, float x, float y, float *u_out, float *v_out)
{
    const float xd = (x - cam->cx) / cam->fx, yd = (y - cam->cy) / cam->fy;
    float u = xd, v = yd;
    int it, ok = 0;
    if (!distorted(cam)) {
        *u_out = xd, *v_out = yd;
        return 1;
    }
    /* Newton on D(u, v) = (xd, yd), from (xd, yd): a few steps for the mild distortion of real lenses */
    for (it = 0; it < LTC_CAMERA_UNDISTORT_ITERS; it++) {
        float ud, vd, J[4], det, du, dv, scale;
        distort_uv(cam->distortion, u, v, &ud, &vd, J);
        det = J[0] * J[3] - J[1] * J[2];
        if (!(det > 1e-6f)) /* past the fold of D (or NaN): no unique inverse here */
            break;
        du = (J[3] * (ud - xd) - J[1] * (vd - yd)) / det;
        dv = (J[0] * (vd - yd) - J[2] * (ud - xd)) / det;
        u -= du;
        v -= dv;
        if (!(u - u == 0.0f && v - v == 0.0f))
            break;
        scale = fabsf(u) > fabsf(v) ? fabsf(u) : fabsf(v);
        scale = scale > 1.0f ? scale : 1.0f;
        if (fabsf(du) <= LTC_CAMERA_UNDISTORT_TOL * scale && fabsf(dv) <= LTC_CAMERA_UNDISTORT_TOL * scale) {
            ok = 1;
            break;
        }
    }
    if (!(u - u == 0.0f && v - v == 0.0f)) /* keep the output finite: the distorted point as the estimate */
        u = xd, v = yd;
    *u_out = u, *v_out = v;
    return ok;
}

ltc_status ltc_camera_look_at(ltc_camera *cam, uint32_t width, uint32_t height, float fov_x, const float eye[3],
                              const float target[3], ltc_error *err)
{
    float f[3], r[3], u[3], up[3] = {0.0f, 0.0f, 1.0f};
    ltc_status st;
    int k;
    if (!cam || !eye || !target)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "camera look-at: NULL argument");
    if (!ltc__finite3(eye) || !ltc__finite3(target))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "camera look-at: eye or target not finite");
    for (k = 0; k < 3; k++)
        f[k] = target[k] - eye[k];
    if (!ltc__normalize3(f, f))
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "camera look-at: eye and target coincide");
    if ((st = ltc_camera_intrinsics(cam, width, height, fov_x, 0.0f, 0.0f, 0.0f, 0.0f, err)) != LTC_OK)
        return st;
    if (fabsf(f[2]) > 0.9999f) /* straight up or down: +Y is the image's up */
        up[1] = 1.0f, up[2] = 0.0f;
    ltc__cross3(f, up, r);
    ltc__normalize3(r, r);
    ltc__cross3(r, f, u);
    for (k = 0; k < 4; k++)
        cam->c2w[12 + k] = k == 3 ? 1.0f : 0.0f;
    for (k = 0; k < 3; k++) {
        cam->c2w[4 * k + 0] = r[k];
        cam->c2w[4 * k + 1] = u[k];
        cam->c2w[4 * k + 2] = -f[k];
        cam->c2w[4 * k + 3] = eye[k];
    }
    return LTC_OK;
}

void ltc_camera_ray(const ltc_camera *cam, float x, float y, float origin[3], float dir[3])
{
    const float *m = cam->c2w;
    float d[3], w[3], len, u, v;
    int r;
    (void)ltc_camera_undistort(cam, x, y, &u, &v);
    d[0] = u;
    d[1] = -v;
    d[2] = -1.0f;
    for (r = 0; r < 3; r++) {
        w[r] = m[4 * r + 0] * d[0] + m[4 * r + 1] * d[1] + m[4 * r + 2] * d[2];
        origin[r] = m[4 * r + 3];
    }
    len = sqrtf(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    if (len > 0.0f)
        len = 1.0f / len;
    for (r = 0; r < 3; r++)
        dir[r] = w[r] * len;
}

int ltc_camera_project(const ltc_camera *cam, const float p[3], float *x, float *y, float *depth)
{
    const float *m = cam->c2w;
    float q[3], c[3];
    int k;
    for (k = 0; k < 3; k++)
        q[k] = p[k] - m[4 * k + 3];
    /* camera coordinates = R^T q (columns of R are the camera axes in world) */
    for (k = 0; k < 3; k++)
        c[k] = m[0 * 4 + k] * q[0] + m[1 * 4 + k] * q[1] + m[2 * 4 + k] * q[2];
    if (!(c[2] < 0.0f))
        return 0;
    *depth = -c[2];
    ltc_camera_distort(cam, c[0] / -c[2], c[1] / c[2], x, y);
    return 1;
}

int ltc_camera_sees_box(const ltc_camera *cam, const float bmin[3], const float bmax[3])
{
    const float *m = cam->c2w;
    /* the field of the pinhole, enlarged by half the image on every side (a distorted lens sees a little more) */
    const float W = (float)cam->width, H = (float)cam->height;
    const float umin = (-cam->cx - 0.5f * W) / cam->fx, umax = (1.5f * W - cam->cx) / cam->fx;
    const float vmin = (-cam->cy - 0.5f * H) / cam->fy, vmax = (1.5f * H - cam->cy) / cam->fy;
    unsigned outside[5] = {0, 0, 0, 0, 0}, corner;
    int k;
    for (corner = 0; corner < 8u; corner++) {
        float p[3], q[3], c[3], X, Y, D;
        for (k = 0; k < 3; k++) {
            p[k] = (corner >> k) & 1u ? bmax[k] : bmin[k];
            q[k] = p[k] - m[4 * k + 3];
        }
        for (k = 0; k < 3; k++)
            c[k] = m[0 * 4 + k] * q[0] + m[1 * 4 + k] * q[1] + m[2 * 4 + k] * q[2];
        X = c[0], Y = -c[1], D = -c[2]; /* u = X / D, v = Y / D, depth D */
        outside[0] += !(D > 0.0f);
        outside[1] += !(X - umin * D >= 0.0f);
        outside[2] += !(umax * D - X >= 0.0f);
        outside[3] += !(Y - vmin * D >= 0.0f);
        outside[4] += !(vmax * D - Y >= 0.0f);
    }
    for (k = 0; k < 5; k++)
        if (outside[k] == 8u)
            return 0;
    return 1;
}

ltc_status ltc_camera_validate(const ltc_camera *cam, ltc_error *err)
{
    int i, j, k;
    if (!cam)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "camera: NULL");
    if (cam->width == 0 || cam->height == 0)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "camera: zero image size");
    if (!present(cam->fx) || !present(cam->fy) || cam->cx - cam->cx != 0.0f || cam->cy - cam->cy != 0.0f)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "camera: focal length / centre not finite and positive");
    for (i = 0; i < 4; i++)
        if (!(fabsf(cam->distortion[i]) <= 1e4f))
            return ltc_error_set(err, LTC_ERR_INVALID_ARG, "camera: distortion coefficient %s is %g (finite, within "
                                 "+-1e4)", i == 0 ? "k1" : i == 1 ? "k2" : i == 2 ? "p1" : "p2",
                                 (double)cam->distortion[i]);
    for (i = 0; i < 16; i++)
        if (cam->c2w[i] - cam->c2w[i] != 0.0f)
            return ltc_error_set(err, LTC_ERR_NOT_FINITE, "camera: transform_matrix[%d][%d] not finite", i / 4,
                                 i % 4);
    if (fabsf(cam->c2w[12]) > 1e-4f || fabsf(cam->c2w[13]) > 1e-4f || fabsf(cam->c2w[14]) > 1e-4f ||
        fabsf(cam->c2w[15] - 1.0f) > 1e-4f)
        return ltc_error_set(err, LTC_ERR_FORMAT, "camera: transform_matrix last row is not (0, 0, 0, 1)");
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            float d = 0.0f;
            for (k = 0; k < 3; k++)
                d += cam->c2w[4 * k + i] * cam->c2w[4 * k + j];
            if (fabsf(d - (i == j ? 1.0f : 0.0f)) > 1e-3f)
                return ltc_error_set(err, LTC_ERR_FORMAT, "camera: transform_matrix rotation is not orthonormal");
        }
    return LTC_OK;
}
