/* The HQP's helpers (sotshell/control/hqp.py) as C calls: the bookkeeping around DAQP (`_DaqpLayout` and
`_equalize_rows`), and the exact and hybrid engines' checks of a warm start (`HQPSolver._fused_checks`).

Why: on talos-limits a tick's DAQP solve is ~150 us, and around it the turn of the unreachable hand's level to rows
of one norm (Givens rotations on a 3 x 3 Gram matrix in Python floats), the check of which levels DAQP left unmet and
the warm start's senses cost another ~30 us in numpy's and Python's per-call overhead for a few hundred flops. These
are the same operations in the same order -- the products by scipy's own BLAS (the function pointers scipy exports
for Cython, as hierarchy_fast.c), the rotations' arithmetic as the Python floats do it (built without fused
multiply-adds) -- so the same answer to the bit as the Python path (tests/test_compiled_hqp.py).

The checks of a warm start (issue 22): a talos-limits tick that the exact or hybrid engine's warm start answers spent
39 of its 110 us of solve in `_fused_checks`' numpy calls (two products, Q^T by dormqr, R^-1 W, a 2 x 3 least norm
and a test on each held row). They are the same tests here; their products are not bound to the Python path's bits
(a check's verdict, not the answer, comes out: the answer is the segment's solve, computed before), and the
verdicts are the Python path's on random segments and on every tick of talos-limits and reach-far measured.

Module `_hqp`: init(dsyrk, dgemv, dgemm, dormqr) once; equalize_rows(R, b); warm_sense(lam, sense, out);
unmet(A, x, up, low, starts, tol) -> [bool per level]; and, for the exact and hybrid engines' warm start,
fused_checks(...) -> (code, thr): `HQPSolver._fused_checks`' tests of the multipliers (see there), and
primal_ok(...): `_guess`'s test of the rows against their intervals. Arrays it cannot
read (a wrong dtype, layout or size) are refused with a ValueError, never misread: the caller then takes the Python
path.
Built on first use by sotshell/control/compiled/__init__.py and kept in the disk cache.
*/
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "buffers.h"

typedef void (*syrk_t)(char *, char *, int *, int *, double *, double *, int *, double *, double *, int *);
typedef void (*gemv_t)(char *, int *, int *, double *, double *, int *, double *, int *, double *, double *, int *);
typedef void (*gemm_t)(char *, char *, int *, int *, int *, double *, double *, int *, double *, int *, double *,
                       double *, int *);
typedef void (*ormqr_t)(char *, char *, int *, int *, int *, double *, int *, double *, double *, int *, double *,
                        int *, int *);

static syrk_t dsyrk_;
static gemv_t dgemv_;
static gemm_t dgemm_;
static ormqr_t dormqr_;
static int ready = 0;
static int ONE = 1;
static double D0 = 0.0, D1 = 1.0;

static void *routine(PyObject *cap) {
    const char *name = PyCapsule_GetName(cap);
    if (name == NULL && PyErr_Occurred()) return NULL;
    return PyCapsule_GetPointer(cap, name);
}

/* init(dsyrk, dgemv, dgemm, dormqr): scipy's capsules. */
static PyObject *py_init(PyObject *self, PyObject *args) {
    PyObject *c[4];
    if (!PyArg_ParseTuple(args, "OOOO", &c[0], &c[1], &c[2], &c[3])) return NULL;
    void *f[4];
    for (int i = 0; i < 4; i++) {
        f[i] = routine(c[i]);
        if (f[i] == NULL) return NULL;
    }
    dsyrk_ = (syrk_t)f[0]; dgemv_ = (gemv_t)f[1]; dgemm_ = (gemm_t)f[2]; dormqr_ = (ormqr_t)f[3];
    ready = 1;
    Py_RETURN_NONE;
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


/* The least-norm c of B c = -g and a unit vector of B's null space for the rows [[g0, a0, a1, a2], [g1, b0, b1,
   b2]], by Gram-Schmidt on B's rows: hqp._min_norm_2x3, the same arithmetic in the same order; 0 where it declines
   (B's singular values not within 1e-6 of each other's scale). */
static int min_norm_2x3(const double *r0, const double *r1, double *c0, double *nv) {
    double g0 = r0[0], a0 = r0[1], a1 = r0[2], a2 = r0[3], g1 = r1[0], b0 = r1[1], b1 = r1[2], b2 = r1[3];
    double na = sqrt(a0 * a0 + a1 * a1 + a2 * a2);
    if (!(na > 0.0)) return 0;
    double q0 = a0 / na, q1 = a1 / na, q2 = a2 / na;
    double r12 = q0 * b0 + q1 * b1 + q2 * b2;
    double p0 = b0 - r12 * q0, p1 = b1 - r12 * q1, p2 = b2 - r12 * q2;
    double r22 = sqrt(p0 * p0 + p1 * p1 + p2 * p2);
    if (!(na * r22 > 1e-6 * (na * na + r12 * r12 + r22 * r22))) return 0;
    p0 = p0 / r22; p1 = p1 / r22; p2 = p2 / r22;
    double z1 = -g0 / na;
    double z2 = (-g1 - r12 * z1) / r22;
    c0[0] = z1 * q0 + z2 * p0; c0[1] = z1 * q1 + z2 * p1; c0[2] = z1 * q2 + z2 * p2;
    nv[0] = q1 * p2 - q2 * p1; nv[1] = q2 * p0 - q0 * p2; nv[2] = q0 * p1 - q1 * p0;
    return 1;
}

/* fused_checks(Js, tgt, xn, qrT, tau, rinvT, WT, wrong, K, mx, m1, on, sgon, sgneg, sign_tol) -> (code, thr):
   HQPSolver._fused_checks and _fused_x1 (hqp.py: the tests, their tolerances and their order), for a segment whose
   checks are those of the level x that exhausts the null space (mx rows from row K of Js) and of the level below it
   (m1 rows), the least-squares level x + 1 having one free dimension of multipliers in 2 coordinates (mx = 3,
   n - K = 2: the usual tick of a controller whose target is out of reach).
   Js: the segment's rows (C order, rows x n); tgt: their targets; xn: the segment's answer; qrT, tau: the QR of the
   head (qrT: K x n C order, the n x K factor in LAPACK's layout); rinvT: R^-1 transposed (C order); WT: a buffer of
   (mx + 2) x n (C order: W, n x (mx + 2), in LAPACK's layout), overwritten; wrong: K values written (code 1);
   on (int32), sgon: the held rows of the head and their sides; sgneg: minus every head row's side.
   code 0: the checks pass; 1: a held row of level x has a multiplier of the wrong sign (wrong = mu * sgneg, below
   thr); 2: no multipliers of level x + 1 of the right signs; 3: not decided here (the SVD case: the Python path). */
static PyObject *py_fused_checks(PyObject *self, PyObject *args) {
    PyObject *Jo, *to, *xo, *qo, *tao, *ro, *wo, *wro, *ono, *sgo, *sno;
    int K, mx, m1;
    double stol;
    if (!PyArg_ParseTuple(args, "OOOOOOOOiiiOOOd", &Jo, &to, &xo, &qo, &tao, &ro, &wo, &wro, &K, &mx, &m1, &ono, &sgo,
                          &sno, &stol))
        return NULL;
    if (not_ready()) return NULL;
    double *Js, *tgt, *xn, *qr, *tau, *rinv, *W, *wrong, *sgon, *sgneg;
    int *on;
    Py_ssize_t n, nJ, nq, nr, nw, non;
    if (get_data(xo, 1, "xn", 'd', 0, (void **)&xn, &n) < 0) return NULL;
    if (K < 1 || mx < 1 || m1 < 1 || n <= K || n > 100000) {
        PyErr_SetString(PyExc_ValueError, "fused_checks: a wrong shape");
        return NULL;
    }
    int r1 = K + mx, r2 = r1 + m1, nc = mx + 2, ni = (int)n;
    if (get_data(Jo, (Py_ssize_t)r2 * n, "Js", 'd', 0, (void **)&Js, &nJ) < 0) return NULL;
    if (get_data(to, r2, "tgt", 'd', 0, (void **)&tgt, NULL) < 0) return NULL;
    if (get_data(qo, (Py_ssize_t)K * n, "qrT", 'd', 0, (void **)&qr, &nq) < 0) return NULL;
    if (get_data(tao, K, "tau", 'd', 0, (void **)&tau, NULL) < 0) return NULL;
    if (get_data(ro, (Py_ssize_t)K * K, "rinvT", 'd', 0, (void **)&rinv, &nr) < 0) return NULL;
    if (get_data(wo, (Py_ssize_t)nc * n, "WT", 'd', 1, (void **)&W, &nw) < 0) return NULL;
    if (get_data(wro, K, "wrong", 'd', 1, (void **)&wrong, NULL) < 0) return NULL;
    if (get_data(ono, 0, "on", 'i', 0, (void **)&on, &non) < 0) return NULL;
    if (get_data(sgo, non, "sgon", 'd', 0, (void **)&sgon, NULL) < 0) return NULL;
    if (get_data(sno, K, "sgneg", 'd', 0, (void **)&sgneg, NULL) < 0) return NULL;
    /* (exact sizes where a larger array would be read wrong: its rows of another length) */
    if (nJ % n != 0 || nq != (Py_ssize_t)K * n || nr != (Py_ssize_t)K * K || nw != (Py_ssize_t)nc * n) {
        PyErr_SetString(PyExc_ValueError, "fused_checks: arrays of other shapes than K, n, mx say");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < non; i++)
        if (on[i] < 0 || on[i] >= K) {
            PyErr_SetString(PyExc_ValueError, "fused_checks: a held row outside the head");
            return NULL;
        }
    if (!(mx == 3 && n - K == 2)) return Py_BuildValue("id", 3, 0.0);
    int m = mx + m1;
    double *res = malloc((size_t)m * sizeof(double)), *M = malloc((size_t)K * nc * sizeof(double));
    double *work = malloc((size_t)nc * sizeof(double));
    if (!res || !M || !work) {
        free(res); free(M); free(work);
        return PyErr_NoMemory();
    }
    int code = 0, info = 0, lwork = nc;
    double thr = 0.0;
    /* res = Js[K:r2] xn - tgt[K:r2]; Js (C order) is its transpose in LAPACK's layout */
    dgemv_("T", &ni, &m, &D1, Js + (size_t)K * n, &ni, xn, &ONE, &D0, res, &ONE);
    for (int i = 0; i < m; i++) res[i] -= tgt[K + i];
    /* W[:, 0] = Js[K:r1]^T res[:mx], W[:, 1] = Js[r1:r2]^T res[mx:], W[:, 2:] = Js[K:r1]^T */
    dgemv_("N", &ni, &mx, &D1, Js + (size_t)K * n, &ni, res, &ONE, &D0, W, &ONE);
    dgemv_("N", &ni, &m1, &D1, Js + (size_t)r1 * n, &ni, res + mx, &ONE, &D0, W + n, &ONE);
    memcpy(W + 2 * n, Js + (size_t)K * n, (size_t)mx * n * sizeof(double));
    dormqr_("L", "T", &ni, &nc, &K, qr, &ni, tau, W, &ni, work, &lwork, &info);
    if (info != 0) {
        code = 3;
        goto done;
    }
    /* M = R^-1 W[:K] (K x nc) */
    dgemm_("N", "N", &K, &nc, &K, &D1, rinv, &K, W, &ni, &D0, M, &K);
    {
        /* level x: its multipliers nu = -mu, mu = M[:, 0]; a held row's of the wrong sign beyond the tolerance */
        double worst = INFINITY, mumax = 0.0, gh2 = 0.0, tmax = 0.0;
        for (int i = 0; i < K; i++) {
            double w = M[i] * sgneg[i];
            wrong[i] = w;
            if (w < worst) worst = w;
            if (fabs(M[i]) > mumax) mumax = fabs(M[i]);
            gh2 += W[i] * W[i];
        }
        if (worst < 0.0) {
            double gn = sqrt(gh2);
            thr = -stol * (gn + mumax);
            for (int i = 0; i < mx; i++)
                if (fabs(tgt[K + i]) > tmax) tmax = fabs(tgt[K + i]);
            if (gn > 1e-9 * (1.0 + tmax) && worst < thr) {
                code = 1;
                goto done;
            }
        }
    }
    {
        /* level x + 1: is there a t with nu(t) = nu0 + N1 t of the right sign on the held rows? */
        double w02 = 0.0, c0[3], nv[3], tmax = 0.0;
        for (int i = 0; i < ni; i++) w02 += W[n + i] * W[n + i];
        double gn = sqrt(w02);
        for (int i = 0; i < m1; i++)
            if (fabs(tgt[r1 + i]) > tmax) tmax = fabs(tgt[r1 + i]);
        int small = gn <= 1e-9 * (1.0 + tmax);
        /* W[K:, 1:] in rows: row r of it is W[K + r, 1 + j] = W[(1 + j) n + K + r] */
        double z0[4], z1[4];
        for (int j = 0; j < 4; j++) {
            z0[j] = W[(size_t)(1 + j) * n + K];
            z1[j] = W[(size_t)(1 + j) * n + K + 1];
        }
        if (!min_norm_2x3(z0, z1, c0, nv)) {
            code = small ? 0 : 3;
            goto done;
        }
        /* V = P [[1, 0], [c0, nv]], P = M[:, 1:] (-nu0, -N1) */
        double vmax = 0.0, t_lo = -INFINITY, t_hi = INFINITY;
        double *P = M + K;
        for (int i = 0; i < K; i++) {
            double v0 = P[i] + P[K + i] * c0[0] + P[2 * K + i] * c0[1] + P[3 * K + i] * c0[2];
            if (fabs(v0) > vmax) vmax = fabs(v0);
        }
        double tol = stol * (gn + vmax);
        for (Py_ssize_t a = 0; a < non; a++) {
            int i = on[a];
            double sd = sgon[a];
            double v0 = P[i] + P[K + i] * c0[0] + P[2 * K + i] * c0[1] + P[3 * K + i] * c0[2];
            double v1 = P[K + i] * nv[0] + P[2 * K + i] * nv[1] + P[3 * K + i] * nv[2];
            double a_ = -v1 * sd, b_ = -tol + v0 * sd;
            if (fabs(a_) > 1e-12 * (1.0 + fabs(b_))) {
                double q = b_ / a_;
                if (a_ > 0.0) {
                    if (q > t_lo) t_lo = q;
                } else if (q < t_hi) {
                    t_hi = q;
                }
                if (t_lo > t_hi) break;
            } else if (!(b_ <= 0.0)) {
                t_lo = INFINITY;
                break;
            }
        }
        code = (t_lo <= t_hi || small) ? 0 : 2;
    }
done:
    free(res); free(M); free(work);
    return Py_BuildValue("id", code, thr);
}


/* primal_ok(J, x, lo, hi, eqrows, expect, feas_tol) -> bool: HQPSolver._guess's primal test of a warm start. v = J x
   (dgemv, as the Python path's), per row +1 above hi + tol, -1 below lo - tol, 0 within (tol = feas_tol (1 + |v|)),
   0 on the rows `eqrows` (int32: the equalities, which it does not look at); whether that is `expect` (bytes, one
   int8 a row). */
static PyObject *py_primal_ok(PyObject *self, PyObject *args) {
    PyObject *Jo, *xo, *lo_, *ho, *eo;
    const char *expect;
    Py_ssize_t ne;
    double ftol;
    if (!PyArg_ParseTuple(args, "OOOOOy#d", &Jo, &xo, &lo_, &ho, &eo, &expect, &ne, &ftol)) return NULL;
    if (not_ready()) return NULL;
    double *J, *x, *lo, *hi;
    int *eq;
    Py_ssize_t n, nJ, neq;
    if (get_data(xo, 1, "x", 'd', 0, (void **)&x, &n) < 0) return NULL;
    Py_ssize_t m = ne;
    if (m < 1 || n > 100000 || m > 10000000 / n) {
        PyErr_SetString(PyExc_ValueError, "primal_ok: a wrong shape");
        return NULL;
    }
    if (get_data(Jo, m * n, "J", 'd', 0, (void **)&J, &nJ) < 0) return NULL;
    if (get_data(lo_, m, "lo", 'd', 0, (void **)&lo, NULL) < 0) return NULL;
    if (get_data(ho, m, "hi", 'd', 0, (void **)&hi, NULL) < 0) return NULL;
    if (get_data(eo, 0, "eqrows", 'i', 0, (void **)&eq, &neq) < 0) return NULL;
    if (nJ != m * n) {
        PyErr_SetString(PyExc_ValueError, "primal_ok: J is not rows x len(x), one row an expected code");
        return NULL;
    }
    signed char *code = malloc((size_t)m);
    double *v = malloc((size_t)m * sizeof(double));
    if (!code || !v) {
        free(code); free(v);
        return PyErr_NoMemory();
    }
    int ni = (int)n, mi = (int)m;
    dgemv_("T", &ni, &mi, &D1, J, &ni, x, &ONE, &D0, v, &ONE);
    for (Py_ssize_t r = 0; r < m; r++) {
        double t = ftol * (1.0 + fabs(v[r]));
        code[r] = (signed char)((v[r] > hi[r] + t) - (v[r] < lo[r] - t));
    }
    int bad = 0;
    for (Py_ssize_t i = 0; i < neq; i++) {
        if (eq[i] < 0 || eq[i] >= m) bad = 1;
        else code[eq[i]] = 0;
    }
    int same = !bad && memcmp(code, expect, (size_t)m) == 0;
    free(code); free(v);
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "primal_ok: an equality row outside J");
        return NULL;
    }
    return PyBool_FromLong(same);
}

static PyMethodDef methods[] = {
    {"init", py_init, METH_VARARGS, "init(dsyrk, dgemv, dgemm)"},
    {"equalize_rows", py_equalize_rows, METH_VARARGS, "equalize_rows(R, b, m, n): R and b turned in place"},
    {"warm_sense", py_warm_sense, METH_VARARGS, "warm_sense(lam, sense, out)"},
    {"unmet", py_unmet, METH_VARARGS, "unmet(A, x, up, low, starts, nk, n, tol) -> [bool per level]"},
    {"primal_ok", py_primal_ok, METH_VARARGS, "primal_ok(J, x, lo, hi, eqrows, expect, feas_tol) -> bool"},
    {"fused_checks", py_fused_checks, METH_VARARGS,
     "fused_checks(Js, tgt, xn, qrT, tau, rinvT, WT, wrong, K, mx, m1, on, sgon, sgneg, sign_tol) -> (code, thr)"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_hqp", NULL, -1, methods};

PyMODINIT_FUNC PyInit__hqp(void) { return PyModule_Create(&module); }
