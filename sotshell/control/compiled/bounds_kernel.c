/* The bounded tasks' arithmetic (sotshell/control/inequality.py, support_polygon.py) as C calls: the bounds of
TaskJointLimits, the upper bounds and the Jacobian rows of TaskSupportPolygon, and its test of whether the feet
moved since the last polygon.

Why (issue 22): on talos-limits these are a dozen numpy calls each on vectors of 8-32 numbers, 25 us a tick of
per-call overhead for a few hundred flops (the tick's whole graph side was ~120 us). They are the same operations in
the same order as the Python paths beside them (elementwise IEEE arithmetic, built without fused multiply-adds; the
minimum and maximum numpy's, a NaN propagated), so the same bits (tests/test_compiled_bounds.py).

Module `_bounds`: joint_bounds(q, inf, sup, vmax, idx, k, margin, lo, hi); polygon_upper(n, d, c, k, margin, scale,
hi) -> the smallest distance to an edge; polygon_jacobian(n, k, Jc, nv, out); feet_held(now, prev, tol) -> bool.
Arrays it cannot read (a wrong dtype, layout or size) are refused with a ValueError, never misread: the caller then
takes the Python path.
Built on first use by sotshell/control/compiled/__init__.py and kept in the disk cache.
*/
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#include "buffers.h"

/* numpy's maximum and minimum: the first argument when it is a NaN or wins, else the second */
static inline double np_max(double a, double b) { return (a >= b || a != a) ? a : b; }
static inline double np_min(double a, double b) { return (a <= b || a != a) ? a : b; }

/* joint_bounds(q, inf, sup, vmax, idx, k, margin, lo, hi): TaskJointLimits' bounds on the joints idx (int32, m of
   them) into lo and hi (m): lo = (inf - q) k, hi = (sup - q) k; clipped to -vmax, vmax unless vmax is empty; lo +=
   margin, hi -= margin; then lo = min(lo, max(hi, 0)), hi = max(hi, lo). */
static PyObject *py_joint_bounds(PyObject *self, PyObject *args) {
    PyObject *qo, *io, *so, *vo, *xo, *lo_, *ho;
    double k, margin;
    if (!PyArg_ParseTuple(args, "OOOOOddOO", &qo, &io, &so, &vo, &xo, &k, &margin, &lo_, &ho)) return NULL;
    double *q, *inf, *sup, *v, *lo, *hi;
    int *idx;
    Py_ssize_t nq, ni, ns, nv, m, nlo, nhi;
    if (get_data(qo, 0, "q", 'd', 0, (void **)&q, &nq) < 0) return NULL;
    if (get_data(io, nq, "inf", 'd', 0, (void **)&inf, &ni) < 0) return NULL;
    if (get_data(so, nq, "sup", 'd', 0, (void **)&sup, &ns) < 0) return NULL;
    if (get_data(vo, 0, "vmax", 'd', 0, (void **)&v, &nv) < 0) return NULL;
    if (get_data(xo, 0, "idx", 'i', 0, (void **)&idx, &m) < 0) return NULL;
    if (get_data(lo_, m, "lo", 'd', 1, (void **)&lo, &nlo) < 0) return NULL;
    if (get_data(ho, m, "hi", 'd', 1, (void **)&hi, &nhi) < 0) return NULL;
    if (ni != nq || ns != nq || (nv && nv != nq) || nlo != m || nhi != m) {
        PyErr_SetString(PyExc_ValueError, "joint_bounds: sizes that do not match");
        return NULL;
    }
    for (Py_ssize_t r = 0; r < m; r++)
        if (idx[r] < 0 || idx[r] >= nq) {
            PyErr_SetString(PyExc_ValueError, "joint_bounds: a joint index outside q");
            return NULL;
        }
    for (Py_ssize_t r = 0; r < m; r++) {
        int i = idx[r];
        double qi = q[i];
        double l = (inf[i] - qi) * k, h = (sup[i] - qi) * k;
        if (nv) {
            l = np_max(l, -v[i]);
            h = np_min(h, v[i]);
        }
        l += margin;
        h -= margin;
        l = np_min(l, np_max(h, 0.0));
        h = np_max(h, l);
        lo[r] = l;
        hi[r] = h;
    }
    Py_RETURN_NONE;
}

/* polygon_upper(n, d, c, k, margin, scale, hi) -> min_i (d_i - n_i.c): the support polygon's k edges (n: k x 2
   outward normals, d: offsets), the CoM c (its x and y); hi_i = ((d_i - margin) - n_i.c) scale for i < k and +inf
   on the rest of hi. n_i.c = n_i0 c_0 + n_i1 c_1. */
static PyObject *py_polygon_upper(PyObject *self, PyObject *args) {
    PyObject *no, *dO, *co, *ho;
    int k;
    double margin, scale;
    if (!PyArg_ParseTuple(args, "OOOiddO", &no, &dO, &co, &k, &margin, &scale, &ho)) return NULL;
    double *n, *d, *c, *hi;
    Py_ssize_t nh;
    if (k < 1) {
        PyErr_SetString(PyExc_ValueError, "polygon_upper: no edge");
        return NULL;
    }
    if (get_data(no, 2 * (Py_ssize_t)k, "n", 'd', 0, (void **)&n, NULL) < 0) return NULL;
    if (get_data(dO, k, "d", 'd', 0, (void **)&d, NULL) < 0) return NULL;
    if (get_data(co, 2, "c", 'd', 0, (void **)&c, NULL) < 0) return NULL;
    if (get_data(ho, k, "hi", 'd', 1, (void **)&hi, &nh) < 0) return NULL;
    double dist = INFINITY;
    for (int i = 0; i < k; i++) {
        double nc = n[2 * i] * c[0] + n[2 * i + 1] * c[1];
        double di = d[i] - nc;
        dist = i == 0 ? di : np_min(dist, di);
        hi[i] = ((d[i] - margin) - nc) * scale;
    }
    for (Py_ssize_t i = k; i < nh; i++) hi[i] = INFINITY;
    return PyFloat_FromDouble(dist);
}

/* polygon_jacobian(n, k, Jc, nv, out): out (rows x nv) row i = n_i0 Jc_0 + n_i1 Jc_1 for i < k (Jc: 2 or more rows of
   nv), the other rows 0. */
static PyObject *py_polygon_jacobian(PyObject *self, PyObject *args) {
    PyObject *no, *jo, *oo;
    int k, nv;
    if (!PyArg_ParseTuple(args, "OiOiO", &no, &k, &jo, &nv, &oo)) return NULL;
    double *n, *J, *out;
    Py_ssize_t nj, nout;
    if (k < 0 || nv < 0) {
        PyErr_SetString(PyExc_ValueError, "polygon_jacobian: a negative size");
        return NULL;
    }
    if (get_data(no, 2 * (Py_ssize_t)k, "n", 'd', 0, (void **)&n, NULL) < 0) return NULL;
    if (get_data(jo, 2 * (Py_ssize_t)nv, "Jc", 'd', 0, (void **)&J, &nj) < 0) return NULL;
    if (get_data(oo, (Py_ssize_t)k * nv, "out", 'd', 1, (void **)&out, &nout) < 0) return NULL;
    if (nv == 0 ? nout != 0 : (nj % nv != 0 || nout % nv != 0)) {
        PyErr_SetString(PyExc_ValueError, "polygon_jacobian: Jc or out is not rows of nv");
        return NULL;
    }
    const double *j0 = J, *j1 = J + nv;
    for (int i = 0; i < k; i++) {
        double a = n[2 * i], b = n[2 * i + 1];
        double *o = out + (Py_ssize_t)i * nv;
        for (int j = 0; j < nv; j++) o[j] = a * j0[j] + b * j1[j];
    }
    for (Py_ssize_t r = (Py_ssize_t)k * nv; r < nout; r++) out[r] = 0.0;
    Py_RETURN_NONE;
}

/* feet_held(now, prev, tol) -> whether every |now - prev| <= tol (a NaN: no). */
static PyObject *py_feet_held(PyObject *self, PyObject *args) {
    PyObject *ao, *bo;
    double tol;
    if (!PyArg_ParseTuple(args, "OOd", &ao, &bo, &tol)) return NULL;
    double *a, *b;
    Py_ssize_t na, nb;
    if (get_data(ao, 0, "now", 'd', 0, (void **)&a, &na) < 0) return NULL;
    if (get_data(bo, na, "prev", 'd', 0, (void **)&b, &nb) < 0) return NULL;
    if (nb != na) {
        PyErr_SetString(PyExc_ValueError, "feet_held: sizes that do not match");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < na; i++)
        if (!(fabs(a[i] - b[i]) <= tol)) Py_RETURN_FALSE;
    Py_RETURN_TRUE;
}

static PyMethodDef methods[] = {
    {"joint_bounds", py_joint_bounds, METH_VARARGS, "joint_bounds(q, inf, sup, vmax, idx, k, margin, lo, hi)"},
    {"polygon_upper", py_polygon_upper, METH_VARARGS, "polygon_upper(n, d, c, k, margin, scale, hi) -> distance"},
    {"polygon_jacobian", py_polygon_jacobian, METH_VARARGS, "polygon_jacobian(n, k, Jc, nv, out)"},
    {"feet_held", py_feet_held, METH_VARARGS, "feet_held(now, prev, tol) -> bool"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_bounds", NULL, -1, methods};

PyMODINIT_FUNC PyInit__bounds(void) { return PyModule_Create(&module); }
