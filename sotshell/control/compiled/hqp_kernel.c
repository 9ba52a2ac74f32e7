/* The HQP's bookkeeping around DAQP (sotshell/control/hqp.py, `_DaqpLayout` and `_equalize_rows`), as C calls.

Why: on talos-limits a tick's DAQP solve is ~150 us, and around it the turn of the unreachable hand's level to rows
of one norm (Givens rotations on a 3 x 3 Gram matrix in Python floats), the check of which levels DAQP left unmet and
the warm start's senses cost another ~30 us in numpy's and Python's per-call overhead for a few hundred flops. These
are the same operations in the same order -- the products by scipy's own BLAS (the function pointers scipy exports
for Cython, as hierarchy_fast.c), the rotations' arithmetic as the Python floats do it (built without fused
multiply-adds) -- so the same answer to the bit as the Python path (tests/test_compiled_hqp.py).

Module `_hqp`: init(dsyrk, dgemv, dgemm) once; equalize_rows(R, b); warm_sense(lam, sense, out);
unmet(A, x, up, low, starts, tol) -> [bool per level]. Arrays it cannot read (a wrong dtype, layout or size) are
refused with a ValueError, never misread: the caller then takes the Python path.
Built on first use by sotshell/control/compiled/__init__.py and kept in the disk cache.
*/
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef void (*syrk_t)(char *, char *, int *, int *, double *, double *, int *, double *, double *, int *);
typedef void (*gemv_t)(char *, int *, int *, double *, double *, int *, double *, int *, double *, double *, int *);
typedef void (*gemm_t)(char *, char *, int *, int *, int *, double *, double *, int *, double *, int *, double *,
                       double *, int *);

static syrk_t dsyrk_;
static gemv_t dgemv_;
static gemm_t dgemm_;
static int ready = 0;
static int ONE = 1;
static double D0 = 0.0, D1 = 1.0;

static void *routine(PyObject *cap) {
    const char *name = PyCapsule_GetName(cap);
    if (name == NULL && PyErr_Occurred()) return NULL;
    return PyCapsule_GetPointer(cap, name);
}

/* init(dsyrk, dgemv, dgemm): scipy's capsules. */
static PyObject *py_init(PyObject *self, PyObject *args) {
    PyObject *c[3];
    if (!PyArg_ParseTuple(args, "OOO", &c[0], &c[1], &c[2])) return NULL;
    void *f[3];
    for (int i = 0; i < 3; i++) {
        f[i] = routine(c[i]);
        if (f[i] == NULL) return NULL;
    }
    dsyrk_ = (syrk_t)f[0]; dgemv_ = (gemv_t)f[1]; dgemm_ = (gemm_t)f[2];
    ready = 1;
    Py_RETURN_NONE;
}

/* A C-contiguous buffer of `itemsize`-byte items of format `fmt` ("d" float64, "i" int32), at least `need` of
   them, writable where asked: its data into *out and its length into *len (items); -1 with a ValueError else. */
static int get_data(PyObject *obj, Py_ssize_t need, const char *what, char fmt, int writable, void **out,
                    Py_ssize_t *len) {
    Py_buffer view;
    int flags = PyBUF_FORMAT | PyBUF_C_CONTIGUOUS | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &view, flags) < 0) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s: a%s C-contiguous %s array is needed", what, writable ? " writable" : "",
                     fmt == 'd' ? "float64" : "int32");
        return -1;
    }
    *out = view.buf;
    Py_ssize_t size = fmt == 'd' ? 8 : 4;
    const char *f = view.format;
    int ok = view.itemsize == size && f != NULL &&
             (f[0] == fmt || ((f[0] == '<' || f[0] == '=') && f[1] == fmt)) && f[f[0] == fmt ? 1 : 2] == '\0';
    Py_ssize_t items = view.len / size;
    PyBuffer_Release(&view);  /* (the caller keeps the array alive) */
    if (!ok) {
        PyErr_Format(PyExc_ValueError, "%s: a %s array is needed", what, fmt == 'd' ? "float64" : "int32");
        return -1;
    }
    if (items < need) {
        PyErr_Format(PyExc_ValueError, "%s: %zd values, %zd needed", what, items, need);
        return -1;
    }
    if (len != NULL) *len = items;
    return 0;
}

static int not_ready(void) {
    if (ready) return 0;
    PyErr_SetString(PyExc_RuntimeError, "init() was not called");
    return 1;
}

/* equalize_rows(R, b): R (m x n) and b (m) turned in place by an orthogonal Q to rows of one norm, as
   hqp._equalize_rows: the Gram matrix's upper triangle by dsyrk, at most m - 1 Givens rotations found on it, then
   R <- Q R (dgemm) and b <- Q b (dgemv). */
static PyObject *py_equalize_rows(PyObject *self, PyObject *args) {
    PyObject *Ro, *bo;
    int m, n;
    if (!PyArg_ParseTuple(args, "OOii", &Ro, &bo, &m, &n)) return NULL;
    if (not_ready()) return NULL;
    if (m < 1 || n < 1) {
        PyErr_SetString(PyExc_ValueError, "equalize_rows: an empty level");
        return NULL;
    }
    double *R, *b;
    if (get_data(Ro, (Py_ssize_t)m * n, "R", 'd', 1, (void **)&R, NULL) < 0) return NULL;
    if (get_data(bo, m, "b", 'd', 1, (void **)&b, NULL) < 0) return NULL;
    size_t mm = (size_t)m * m;
    double *G = calloc(mm, sizeof(double)), *M = malloc(mm * sizeof(double)), *Q = calloc(mm, sizeof(double));
    double *d = malloc(m * sizeof(double)), *tmp = malloc((size_t)m * n * sizeof(double));
    double *bt = malloc(m * sizeof(double));
    int *fr = malloc(m * sizeof(int));
    if (!G || !M || !Q || !d || !tmp || !bt || !fr) {
        free(G); free(M); free(Q); free(d); free(tmp); free(bt); free(fr);
        return PyErr_NoMemory();
    }
    /* R (C order, m x n) is R^T in column-major order (n x m, lda n): R R^T = (R^T)^T R^T, "T" */
    dsyrk_("U", "T", &m, &n, &D1, R, &n, &D0, G, &m);
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) M[i * m + j] = i <= j ? G[i + j * m] : G[j + i * m];
    double mu = 0.0;
    for (int k = 0; k < m; k++) {
        d[k] = M[k * m + k];
        mu += d[k];
    }
    mu = mu / (double)m;
    for (int k = 0; k < m; k++) {
        Q[k * m + k] = 1.0;
        fr[k] = k;
    }
    int nf = m;
    for (int it = 0; it < m - 1; it++) {
        int i = fr[0], j = fr[0];
        for (int a = 0; a < nf; a++) {
            int k = fr[a];
            if (d[k] < d[i]) i = k;
            else if (d[k] > d[j]) j = k;
        }
        double di = d[i], dj = d[j], mij = M[i * m + j];
        if (!(dj - di > 1e-15 * mu)) break;
        double x = mij * mij - (dj - mu) * (di - mu);
        double disc = sqrt((0.0 > x) ? 0.0 : x);
        double den = mij + copysign(disc, mij);
        double t = den != 0.0 ? -(di - mu) / den : 0.0;
        double c = 1.0 / sqrt(1.0 + t * t);
        double sn = t * c;
        int w = 0, gone = 0;  /* free.remove(i): its first occurrence, the order kept */
        for (int a = 0; a < nf; a++) {
            if (!gone && fr[a] == i) {
                gone = 1;
                continue;
            }
            fr[w++] = fr[a];
        }
        nf = w;
        for (int a = 0; a < nf; a++) {
            int k = fr[a];
            if (k != j) {
                double v = c * M[j * m + k] - sn * M[i * m + k];
                M[j * m + k] = v;
                M[k * m + j] = v;
            }
        }
        d[j] = di + dj - mu;
        for (int k = 0; k < m; k++) {
            double qa = Q[i * m + k], qe = Q[j * m + k];
            Q[i * m + k] = c * qa + sn * qe;
            Q[j * m + k] = c * qe - sn * qa;
        }
    }
    /* Q in C order is Q^T in column-major: (Q R)^T = R^T Q^T, and Q b = (Q^T)^T b */
    dgemm_("N", "N", &n, &m, &m, &D1, R, &n, Q, &m, &D0, tmp, &n);
    dgemv_("T", &m, &m, &D1, Q, &m, b, &ONE, &D0, bt, &ONE);
    memcpy(R, tmp, (size_t)m * n * sizeof(double));
    memcpy(b, bt, m * sizeof(double));
    free(G); free(M); free(Q); free(d); free(tmp); free(bt); free(fr);
    Py_RETURN_NONE;
}

/* warm_sense(lam, sense, out): out = sense | 1 where lam != 0 | 2 where lam < 0 (int32; DAQP's warm start). */
static PyObject *py_warm_sense(PyObject *self, PyObject *args) {
    PyObject *lo, *so, *oo;
    if (!PyArg_ParseTuple(args, "OOO", &lo, &so, &oo)) return NULL;
    double *lam;
    int *sense, *out;
    Py_ssize_t n;
    if (get_data(so, 0, "sense", 'i', 0, (void **)&sense, &n) < 0) return NULL;
    if (get_data(lo, n, "lam", 'd', 0, (void **)&lam, NULL) < 0) return NULL;
    if (get_data(oo, n, "out", 'i', 1, (void **)&out, NULL) < 0) return NULL;
    for (Py_ssize_t i = 0; i < n; i++) {
        int v = sense[i];
        if (lam[i] != 0.0) v |= 1;
        if (lam[i] < 0.0) v |= 2;
        out[i] = v;
    }
    Py_RETURN_NONE;
}

/* unmet(A, x, up, low, starts, nk, n, tol) -> [off, ...]: for each level (rows starts[k] to starts[k + 1], the last
   to nk) whether a row of v = A x (dgemv) is further than tol (1 + |v|) from its interval [low, up]. */
static PyObject *py_unmet(PyObject *self, PyObject *args) {
    PyObject *Ao, *xo, *uo, *lo, *so;
    int nk, n;
    double tol;
    if (!PyArg_ParseTuple(args, "OOOOOiid", &Ao, &xo, &uo, &lo, &so, &nk, &n, &tol)) return NULL;
    if (not_ready()) return NULL;
    if (nk < 0 || n < 1) {
        PyErr_SetString(PyExc_ValueError, "unmet: a wrong shape");
        return NULL;
    }
    double *A, *x, *up, *low;
    long long *st64 = NULL;
    Py_ssize_t nlev;
    if (get_data(Ao, (Py_ssize_t)nk * n, "A", 'd', 0, (void **)&A, NULL) < 0) return NULL;
    if (get_data(xo, n, "x", 'd', 0, (void **)&x, NULL) < 0) return NULL;
    if (get_data(uo, nk, "up", 'd', 0, (void **)&up, NULL) < 0) return NULL;
    if (get_data(lo, nk, "low", 'd', 0, (void **)&low, NULL) < 0) return NULL;
    /* starts: int64 (numpy's intp here) */
    Py_buffer view;
    if (PyObject_GetBuffer(so, &view, PyBUF_FORMAT | PyBUF_C_CONTIGUOUS) < 0) return NULL;
    int ok = view.itemsize == 8 && view.format != NULL && strchr("lq", view.format[strlen(view.format) - 1]);
    st64 = (long long *)view.buf;
    nlev = view.len / 8;
    PyBuffer_Release(&view);
    if (!ok) {
        PyErr_SetString(PyExc_ValueError, "starts: an int64 array is needed");
        return NULL;
    }
    for (Py_ssize_t k = 0; k < nlev; k++)
        if (st64[k] < 0 || st64[k] >= nk || (k > 0 && st64[k] <= st64[k - 1])) {
            PyErr_SetString(PyExc_ValueError, "starts: increasing row indices within A are needed");
            return NULL;
        }
    double *v = malloc((nk > 0 ? nk : 1) * sizeof(double));
    if (!v) return PyErr_NoMemory();
    if (nk > 0) dgemv_("T", &n, &nk, &D1, A, &n, x, &ONE, &D0, v, &ONE);
    PyObject *res = PyList_New(nlev);
    if (!res) {
        free(v);
        return NULL;
    }
    for (Py_ssize_t k = 0; k < nlev; k++) {
        long long a = st64[k], e = k + 1 < nlev ? st64[k + 1] : nk;
        int off = 0;
        for (long long r = a; r < e && !off; r++) {
            double p = v[r] - up[r], q = low[r] - v[r];
            if (isnan(p) || isnan(q)) continue;
            double far = p > q ? p : q;
            if (far > tol * (1.0 + fabs(v[r]))) off = 1;
        }
        PyObject *b = off ? Py_True : Py_False;
        Py_INCREF(b);
        PyList_SET_ITEM(res, k, b);
    }
    free(v);
    return res;
}

static PyMethodDef methods[] = {
    {"init", py_init, METH_VARARGS, "init(dsyrk, dgemv, dgemm)"},
    {"equalize_rows", py_equalize_rows, METH_VARARGS, "equalize_rows(R, b, m, n): R and b turned in place"},
    {"warm_sense", py_warm_sense, METH_VARARGS, "warm_sense(lam, sense, out)"},
    {"unmet", py_unmet, METH_VARARGS, "unmet(A, x, up, low, starts, nk, n, tol) -> [bool per level]"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_hqp", NULL, -1, methods};

PyMODINIT_FUNC PyInit__hqp(void) { return PyModule_Create(&module); }
