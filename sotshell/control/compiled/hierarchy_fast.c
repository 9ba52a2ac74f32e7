/* The fast path of the hierarchy solver (sotshell/control/solver.py, HierarchySolver._solve_fast) as one call.

Why: on a robot's stack (tens of rows, 30-40 columns) the fast path's 18 LAPACK/BLAS calls cost about as much in
their Python wrappers as in their arithmetic. This is the same sequence of the same routines -- LAPACK and BLAS
from scipy's own library, whose function pointers scipy exports for Cython (scipy.linalg.cython_lapack /
cython_blas): nothing is linked here -- with the same arguments and workspace sizes as the Python path's calls, so
the same algorithms, the same certificates, the same declines and the same answer to the bit
(tests/test_compiled_solver.py). A decline changes nothing the caller reads but the head's buffer: the Python fast
path then runs again and says where the robust path resumes.

Module `_hierarchy_fast`: init(capsules...) once, plan(...) -> a plan capsule per stack shape;
solve(plan, J, e, head, out, lim) and solve_rows(plan, J, e, head, out, rtol, total) -> (status, lu): 0 solved
(out is qdot, head holds the QR, the plan's tau and rinv are set), 1 declined, 2 (solve_rows) rows not finite.
Built on first use by sotshell/control/compiled/__init__.py and kept in the disk cache.
*/
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef void (*geqrf_t)(int *, int *, double *, int *, double *, double *, int *, int *);
typedef void (*trtri_t)(char *, char *, int *, double *, int *, int *);
typedef void (*ormqr_t)(char *, char *, int *, int *, int *, double *, int *, double *, double *, int *, double *,
                        int *, int *);
typedef void (*posv_t)(char *, int *, int *, double *, int *, double *, int *, int *);
typedef void (*gesv_t)(int *, int *, double *, int *, int *, double *, int *, int *);
typedef void (*syrk_t)(char *, char *, int *, int *, double *, double *, int *, double *, double *, int *);
typedef void (*gemv_t)(char *, int *, int *, double *, double *, int *, double *, int *, double *, double *, int *);
typedef void (*gemm_t)(char *, char *, int *, int *, int *, double *, double *, int *, double *, int *, double *,
                       double *, int *);
typedef double (*nrm2_t)(int *, double *, int *);

static geqrf_t dgeqrf_;
static trtri_t dtrtri_;
static ormqr_t dormqr_;
static posv_t dposv_;
static gesv_t dgesv_;
static syrk_t dsyrk_;
static gemv_t dgemv_;
static gemm_t dgemm_;
static nrm2_t dnrm2_;
static int ready = 0;

static int ONE = 1;
static double D0 = 0.0, D1 = 1.0, DM1 = -1.0;

typedef struct {
    int n, K, nb, has_x, m, r;
    int *b0, *b1;          /* the head levels' rows [b0, b1) */
    double lam_x, lam2max, dthr_max, drop, margin, gram_rcond, neumann_rho;
    double *lam_rows;      /* lambda_i^2 of each head row's level (zero damping: a negligible one) */
    double *rinv, *tau;    /* the caller's arrays (fast_state): R^{-1} (K x K, column-major), tau (K) */
    double *y, *ey, *dmat, *G, *w, *bt, *b, *work;
    int *ipiv;
    int lwork_qr;
    PyObject *keep;        /* the caller's arrays, kept alive */
} plan_t;

static void plan_free(PyObject *cap) {
    plan_t *p = (plan_t *)PyCapsule_GetPointer(cap, "sotshell.hierarchy_plan");
    if (!p) return;
    free(p->b0); free(p->b1); free(p->lam_rows);
    free(p->y); free(p->ey); free(p->dmat); free(p->G); free(p->w); free(p->bt); free(p->b); free(p->work);
    free(p->ipiv);
    Py_XDECREF(p->keep);
    free(p);
}

static void *routine(PyObject *cap) {
    const char *name = PyCapsule_GetName(cap);
    if (name == NULL && PyErr_Occurred()) return NULL;
    return PyCapsule_GetPointer(cap, name);
}

/* init(dgeqrf, dtrtri, dormqr, dposv, dgesv, dsyrk, dgemv, dgemm, dnrm2): scipy's capsules. */
static PyObject *py_init(PyObject *self, PyObject *args) {
    PyObject *c[9];
    if (!PyArg_ParseTuple(args, "OOOOOOOOO", &c[0], &c[1], &c[2], &c[3], &c[4], &c[5], &c[6], &c[7], &c[8]))
        return NULL;
    void *f[9];
    for (int i = 0; i < 9; i++) {
        f[i] = routine(c[i]);
        if (f[i] == NULL) return NULL;
    }
    dgeqrf_ = (geqrf_t)f[0]; dtrtri_ = (trtri_t)f[1]; dormqr_ = (ormqr_t)f[2]; dposv_ = (posv_t)f[3];
    dgesv_ = (gesv_t)f[4]; dsyrk_ = (syrk_t)f[5]; dgemv_ = (gemv_t)f[6]; dgemm_ = (gemm_t)f[7];
    dnrm2_ = (nrm2_t)f[8];
    ready = 1;
    Py_RETURN_NONE;
}

/* Into *out, the float64 data of an array of `need` values at least, C-contiguous (or Fortran-contiguous:
   `fortran`), writable where `writable`: 0; -1 with a ValueError otherwise (a wrong dtype, layout or size is
   refused, never read). */
static int get_data(PyObject *obj, Py_ssize_t need, const char *what, int fortran, int writable, double **out) {
    Py_buffer view;
    int flags = PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0) | (fortran ? PyBUF_F_CONTIGUOUS : PyBUF_C_CONTIGUOUS);
    if (PyObject_GetBuffer(obj, &view, flags) < 0) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s: a%s %s-contiguous float64 array is needed", what,
                     writable ? " writable" : "", fortran ? "Fortran" : "C");
        return -1;
    }
    *out = (double *)view.buf;
    Py_ssize_t len = view.len;
    int ok = view.itemsize == 8 && view.format != NULL && (strcmp(view.format, "d") == 0 ||
                                                            strcmp(view.format, "<d") == 0 ||
                                                            strcmp(view.format, "=d") == 0);
    PyBuffer_Release(&view);  /* (the caller keeps the array alive) */
    if (!ok) {
        PyErr_Format(PyExc_ValueError, "%s: a float64 array is needed", what);
        return -1;
    }
    if (len < need * (Py_ssize_t)sizeof(double)) {
        PyErr_Format(PyExc_ValueError, "%s: %zd values, %zd needed", what, len / (Py_ssize_t)sizeof(double), need);
        return -1;
    }
    return 0;
}

/* plan(n, K, x_rows (0: no level exhausts the null space), lam_x, lam2max, dthr_max, drop, margin,
        gram_rcond, neumann_rho, sizes (head levels' rows), lam2 (theirs),
        rinv (K x K, Fortran), tau (K)) */
static PyObject *py_plan(PyObject *self, PyObject *args) {
    int n, K, m;
    double lam_x, lam2max, dthr_max, drop, margin, gram_rcond, neumann_rho;
    PyObject *sizes, *lam2, *rinv, *tau;
    if (!PyArg_ParseTuple(args, "iiidddddddOOOO", &n, &K, &m, &lam_x, &lam2max, &dthr_max, &drop, &margin,
                          &gram_rcond, &neumann_rho, &sizes, &lam2, &rinv, &tau))
        return NULL;
    Py_ssize_t nb = PySequence_Length(sizes);
    if (nb < 0 || PySequence_Length(lam2) != nb) {
        PyErr_SetString(PyExc_ValueError, "sizes and lam2 differ in length");
        return NULL;
    }
    plan_t *p = (plan_t *)calloc(1, sizeof(plan_t));
    if (!p) return PyErr_NoMemory();
    p->n = n; p->K = K; p->nb = (int)nb; p->has_x = m > 0; p->m = m; p->r = n - K;
    p->lam_x = lam_x; p->lam2max = lam2max; p->dthr_max = dthr_max; p->drop = drop; p->margin = margin;
    p->gram_rcond = gram_rcond; p->neumann_rho = neumann_rho;
    int r = p->r, kk = K > 0 ? K : 1, rr = r > 0 ? r : 1, mm = m > 0 ? m : 1;
    p->b0 = malloc(sizeof(int) * (nb + 1)); p->b1 = malloc(sizeof(int) * (nb + 1));
    p->lam_rows = malloc(sizeof(double) * kk);
    p->y = malloc(sizeof(double) * kk); p->ey = malloc(sizeof(double) * kk);
    p->dmat = malloc(sizeof(double) * kk * kk); p->ipiv = malloc(sizeof(int) * kk);
    p->G = malloc(sizeof(double) * (size_t)n * n);
    p->w = malloc(sizeof(double) * (size_t)n * (rr + 1));
    p->bt = malloc(sizeof(double) * (size_t)mm * n);
    p->b = malloc(sizeof(double) * mm);
    p->lwork_qr = 3 * K > 1 ? 3 * K : 1;  /* scipy's dgeqrf default */
    int lw = p->lwork_qr > rr + 1 ? p->lwork_qr : rr + 1;
    p->work = malloc(sizeof(double) * (lw + n));
    if (!p->b0 || !p->b1 || !p->lam_rows || !p->y || !p->ey || !p->dmat || !p->ipiv || !p->G || !p->w ||
        !p->bt || !p->b || !p->work) {
        PyObject *cap = PyCapsule_New(p, "sotshell.hierarchy_plan", plan_free);
        Py_XDECREF(cap);
        return PyErr_NoMemory();
    }
    int row = 0;
    long total = 0;
    for (Py_ssize_t i = 0; i < nb; i++) {
        PyObject *s = PySequence_GetItem(sizes, i), *l = PySequence_GetItem(lam2, i);
        long sz = s ? PyLong_AsLong(s) : -1;
        double lv = l ? PyFloat_AsDouble(l) : 0.0;
        Py_XDECREF(s); Py_XDECREF(l);
        if (PyErr_Occurred()) { PyObject *cap = PyCapsule_New(p, "sotshell.hierarchy_plan", plan_free); Py_XDECREF(cap); return NULL; }
        if (sz < 0 || (total += sz) > K) { PyErr_SetString(PyExc_ValueError, "the head's sizes do not sum to K"); }
        if (PyErr_Occurred()) { PyObject *cap = PyCapsule_New(p, "sotshell.hierarchy_plan", plan_free); Py_XDECREF(cap); return NULL; }
        p->b0[i] = row; p->b1[i] = row + (int)sz;
        for (long j = 0; j < sz && row < K; j++) p->lam_rows[row++] = lv;
    }
    PyObject *cap = PyCapsule_New(p, "sotshell.hierarchy_plan", plan_free);
    if (!cap) { free(p); return NULL; }
    if (row != K || total != K) { Py_DECREF(cap); PyErr_SetString(PyExc_ValueError, "the head's sizes do not sum to K"); return NULL; }
    if (get_data(rinv, (Py_ssize_t)K * K, "rinv", 1, 1, &p->rinv) < 0 || get_data(tau, K, "tau", 0, 1, &p->tau) < 0) {
        Py_DECREF(cap);
        return NULL;
    }
    p->keep = Py_BuildValue("(OO)", rinv, tau);
    if (!p->keep) { Py_DECREF(cap); return NULL; }
    return cap;
}

static double fnorm(int len, double *a) { return dnrm2_(&len, a, &ONE); }

/* solve(plan, J, e, head, out, lim) -> (status, lu): status 0 solved, 1 declined; lu 1 when the head levels
   were solved by an LU (the damping not small against every singular value), else 0 (one Neumann correction).
   J: the stacked rows (rows x n, C order), e: their targets (not written), head: J's first K rows copied (K x
   n, C order = the n x K column-major J_head^T: factored in place), out: qdot (n). */
static PyObject *run(plan_t *p, double *J, double *e, double *qr, double *out, double lim);

static PyObject *py_solve(PyObject *self, PyObject *args) {
    PyObject *cap, *Jo, *eo, *ho, *oo;
    double lim;
    if (!PyArg_ParseTuple(args, "OOOOOd", &cap, &Jo, &eo, &ho, &oo, &lim)) return NULL;
    if (!ready) { PyErr_SetString(PyExc_RuntimeError, "init() first"); return NULL; }
    plan_t *p = (plan_t *)PyCapsule_GetPointer(cap, "sotshell.hierarchy_plan");
    if (!p) return NULL;
    int n = p->n, K = p->K, m = p->m;
    double *J, *e, *qr, *out;
    if (get_data(Jo, (Py_ssize_t)(K + m) * n, "J", 0, 0, &J) < 0 || get_data(eo, K + m, "e", 0, 0, &e) < 0 ||
        get_data(ho, (Py_ssize_t)K * n, "head", 0, 1, &qr) < 0 || get_data(oo, n, "out", 0, 1, &out) < 0)
        return NULL;
    return run(p, J, e, qr, out, lim);
}

/* solve_rows(plan, J, e, head, out, rtol, total) -> (status, lu): `solve` with what `solve_stacked` does before
   it when there is no q0: the norms of J (total x n) and e (total) -- status 2 when one is not finite (nothing
   else done) --, J's head copied into head, lim = rtol |J|. */
static PyObject *py_solve_rows(PyObject *self, PyObject *args) {
    PyObject *cap, *Jo, *eo, *ho, *oo;
    double rtol;
    int total;
    if (!PyArg_ParseTuple(args, "OOOOOdi", &cap, &Jo, &eo, &ho, &oo, &rtol, &total)) return NULL;
    if (!ready) { PyErr_SetString(PyExc_RuntimeError, "init() first"); return NULL; }
    plan_t *p = (plan_t *)PyCapsule_GetPointer(cap, "sotshell.hierarchy_plan");
    if (!p) return NULL;
    int n = p->n, K = p->K, m = p->m;
    if (total < K + m) {
        PyErr_Format(PyExc_ValueError, "total: %d rows, %d needed", total, K + m);
        return NULL;
    }
    double *J, *e, *qr, *out;
    if (get_data(Jo, (Py_ssize_t)total * n, "J", 0, 0, &J) < 0 || get_data(eo, total, "e", 0, 0, &e) < 0 ||
        get_data(ho, (Py_ssize_t)K * n, "head", 0, 1, &qr) < 0 || get_data(oo, n, "out", 0, 1, &out) < 0)
        return NULL;
    double scale = fnorm(total * n, J);
    if (!(isfinite(scale) && isfinite(fnorm(total, e)))) return Py_BuildValue("(ii)", 2, 0);
    memcpy(qr, J, sizeof(double) * (size_t)K * n);
    return run(p, J, e, qr, out, rtol * scale);
}

static PyObject *run(plan_t *p, double *J, double *e, double *qr, double *out, double lim) {
    int n = p->n, K = p->K, r = p->r, m = p->m, info = 0;
    double *y = p->y, *rinv = p->rinv, *tau = p->tau;
    int lu = 0;
    char U = 'U', N = 'N', T = 'T', L = 'L';
    if (K) {
        /* Householder QR of J_head^T (n x K), in place */
        dgeqrf_(&n, &K, qr, &n, tau, p->work, &p->lwork_qr, &info);
        if (info != 0) return Py_BuildValue("(ii)", 1, 0);
        /* R^{-1}: R's upper triangle, inverted */
        for (int j = 0; j < K; j++) {
            for (int i = 0; i <= j; i++) rinv[i + j * K] = qr[i + (size_t)j * n];
            for (int i = j + 1; i < K; i++) rinv[i + j * K] = 0.0;
        }
        dtrtri_(&U, &N, &K, rinv, &K, &info);
        if (info != 0) return Py_BuildValue("(ii)", 1, 0);
        double nrm = fnorm(K * K, rinv);
        double thr = lim > p->dthr_max ? lim : p->dthr_max;
        /* the bound through the whole inverse failed: the Python path looks at each level's own block (numpy's
           norm of it, which this file does not compute to the bit) and says where the robust path resumes */
        if (!(nrm * p->margin * thr < 1.0)) return Py_BuildValue("(ii)", 1, 0);
        /* y = R^{-T} e_head; ey = E R^{-T} e_head with E's blocks lambda_i^2 R_ii^{-1} */
        dgemv_(&T, &K, &K, &D1, rinv, &K, e, &ONE, &D0, y, &ONE);
        double *dmat = p->dmat;
        for (int j = 0; j < K; j++)
            for (int i = 0; i < K; i++) {
                int same = 0;
                for (int f = 0; f < p->nb; f++)
                    if (i >= p->b0[f] && i < p->b1[f]) { same = j >= p->b0[f] && j < p->b1[f]; break; }
                dmat[i + j * K] = same ? rinv[i + j * K] * p->lam_rows[i] : 0.0;
            }
        dgemv_(&N, &K, &K, &D1, dmat, &K, y, &ONE, &D0, p->ey, &ONE);
        if (p->lam2max * nrm * nrm <= p->neumann_rho) {
            dgemv_(&T, &K, &K, &DM1, rinv, &K, p->ey, &ONE, &D1, y, &ONE);
        } else {  /* one LU of R^T + E */
            for (int j = 0; j < K; j++)
                for (int i = j; i < K; i++) dmat[i + j * K] += qr[j + (size_t)i * n];
            memcpy(y, e, sizeof(double) * K);
            dgesv_(&K, &ONE, dmat, &K, p->ipiv, y, &K, &info);
            lu = 1;
            if (info != 0) return Py_BuildValue("(ii)", 1, lu);
        }
    }
    if (p->has_x) {
        double lam = p->lam_x, *G = p->G, *b = p->b, *yr = p->work;  /* (yr: r values, before the LAPACK work) */
        double *jx = J + (size_t)K * n, *z = NULL, *bt;
        memcpy(b, e + K, sizeof(double) * m);
        int rp1 = r + 1;
        if (K) {
            /* [[y, 0], [0, I_r]] -> Q [...]: qdot_head (column 0) and the null-space basis Z (columns 1..r) */
            double *w = p->w;
            memset(w, 0, sizeof(double) * (size_t)n * rp1);
            memcpy(w, y, sizeof(double) * K);
            for (int j = 0; j < r; j++) w[K + j + (size_t)(j + 1) * n] = 1.0;
            double *wk = p->work + n;
            dormqr_(&L, &N, &n, &rp1, &K, qr, &n, tau, w, &n, wk, &rp1, &info);
            z = w + n;
            bt = p->bt;  /* B^T = J_x Z, m x r column-major */
            dgemm_(&T, &N, &m, &r, &n, &D1, jx, &n, z, &n, &D0, bt, &m);
            dgemv_(&T, &n, &m, &DM1, jx, &n, w, &ONE, &D1, b, &ONE);  /* b = e_x - J_x qdot_head */
        } else {
            bt = jx;  /* (r = n; J_x itself, the column-major n x m J_x^T) */
        }
        /* G = B B^T + lambda^2 I (upper triangle), yr = B b */
        memset(G, 0, sizeof(double) * (size_t)r * r);
        for (int i = 0; i < r; i++) G[i + (size_t)i * r] = lam * lam;
        if (K) {
            dsyrk_(&U, &T, &r, &m, &D1, bt, &m, &D1, G, &r);
            dgemv_(&T, &m, &r, &D1, bt, &m, b, &ONE, &D0, yr, &ONE);
        } else {
            dsyrk_(&U, &N, &r, &m, &D1, bt, &n, &D1, G, &r);
            dgemv_(&N, &n, &m, &D1, bt, &n, b, &ONE, &D0, yr, &ONE);
        }
        int info2 = 0;
        dposv_(&U, &r, &ONE, G, &r, yr, &r, &info);
        double tr = fnorm(r * r, G);
        tr *= tr;
        dtrtri_(&U, &N, &r, G, &r, &info2);
        double lmin = 0.0;
        if (info == 0 && info2 == 0) {
            double u = fnorm(r * r, G);
            lmin = 1.0 / (u * u);
        }
        double st = lim > p->drop * lam ? lim : p->drop * lam;
        double sthr = p->margin * st;
        if (!(lmin >= p->gram_rcond * tr && lmin >= 2.0 * lam * lam + sthr * sthr)) return Py_BuildValue("(ii)", 1, lu);
        if (K) {
            memcpy(out, p->w, sizeof(double) * n);
            dgemv_(&N, &n, &r, &D1, z, &n, yr, &ONE, &D1, out, &ONE);
        } else {
            memcpy(out, yr, sizeof(double) * n);
        }
    } else if (K) {
        memset(out, 0, sizeof(double) * n);
        memcpy(out, y, sizeof(double) * K);
        dormqr_(&L, &N, &n, &ONE, &K, qr, &n, tau, out, &n, p->work, &ONE, &info);
    } else {
        memset(out, 0, sizeof(double) * n);
    }
    return Py_BuildValue("(ii)", 0, lu);
}

static PyMethodDef methods[] = {
    {"init", py_init, METH_VARARGS, "init(dgeqrf, dtrtri, dormqr, dposv, dgesv, dsyrk, dgemv, dgemm, dnrm2)"},
    {"plan", py_plan, METH_VARARGS, "plan(n, K, x_rows, lam_x, lam2max, dthr_max, drop, margin, gram_rcond, "
                                    "neumann_rho, sizes, lam2, rinv, tau) -> plan"},
    {"solve", py_solve, METH_VARARGS, "solve(plan, J, e, head, out, lim) -> (status, lu)"},
    {"solve_rows", py_solve_rows, METH_VARARGS, "solve_rows(plan, J, e, head, out, rtol, total) -> (status, lu)"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_hierarchy_fast", NULL, -1, methods};

PyMODINIT_FUNC PyInit__hierarchy_fast(void) { return PyModule_Create(&module); }
