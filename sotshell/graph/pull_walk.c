/* The pull path's loop (sotshell/graph/signal.py, Output._walk) in C: the same steps in the same order.

Why: a tick pulls tens to hundreds of outputs, and for each the loop's own bookkeeping (time stamps, versions, the
inputs' values) cost as much in Python as a small numpy computation (a chain of Add<vector>: 0.6 us an output
beside numpy's 0.4 us add). Here the signals' slots are read and written at their offsets (the member
descriptors of Signal, Output and Input's __slots__, taken once by init()), and the entities' functions and the
nested pulls are called as Python calls, as before: every value, time and version the Python loop would give.

Module `_pull_walk`: init(Output, Input, versions) once; walk(plan, t, recheck) -> 0 done, 1 an output has no
value and no function (the caller raises SignalError); on an exception the output being brought up to t has its
time put back and is named on the exception (`_sot_walk_failed`) and by failed() (the caller maps the exception as
the Python loop does).
Built on first use by sotshell/native.py and kept in the disk cache; without it the Python loop runs.
*/
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>

static Py_ssize_t off_value = -1, off_time, off_version, off_seen, off_always, off_func, off_source;
static PyTypeObject *input_type = NULL;
static PyObject *versions = NULL;
static PyObject *failed = NULL;
static PyObject *s_failed_attr = NULL; /* "_sot_walk_failed": the failed output, named on the exception */

#define SLOT(o, off) (*(PyObject **)((char *)(o) + (off)))

static int slot_offset(PyObject *cls, const char *name, Py_ssize_t *out) {
    PyObject *d = PyObject_GetAttrString(cls, name);
    if (d == NULL) return -1;
    if (!PyObject_TypeCheck(d, &PyMemberDescr_Type)) {
        Py_DECREF(d);
        PyErr_Format(PyExc_TypeError, "%s is not a slot", name);
        return -1;
    }
    PyMemberDef *m = ((PyMemberDescrObject *)d)->d_member;
    if (m->type != T_OBJECT_EX && m->type != T_OBJECT) {
        Py_DECREF(d);
        PyErr_Format(PyExc_TypeError, "%s is not an object slot", name);
        return -1;
    }
    *out = m->offset;
    Py_DECREF(d);
    return 0;
}

static PyObject *init(PyObject *self, PyObject *args) {
    PyObject *out_cls, *in_cls, *counter;
    if (!PyArg_ParseTuple(args, "OOO", &out_cls, &in_cls, &counter)) return NULL;
    if (!PyType_Check(in_cls)) {
        PyErr_SetString(PyExc_TypeError, "Input must be a class");
        return NULL;
    }
    if (slot_offset(out_cls, "value", &off_value) || slot_offset(out_cls, "time", &off_time) ||
        slot_offset(out_cls, "version", &off_version) || slot_offset(out_cls, "_seen", &off_seen) ||
        slot_offset(out_cls, "always", &off_always) || slot_offset(out_cls, "_func", &off_func) ||
        slot_offset(in_cls, "source", &off_source))
        return NULL;
    if (s_failed_attr == NULL && (s_failed_attr = PyUnicode_InternFromString("_sot_walk_failed")) == NULL) return NULL;
    Py_XSETREF(input_type, (PyTypeObject *)Py_NewRef(in_cls));
    Py_XSETREF(versions, Py_NewRef(counter));
    Py_RETURN_NONE;
}

/* A slot's value (borrowed); NULL with AttributeError when it was never set. */
static inline PyObject *get(PyObject *o, Py_ssize_t off, const char *name) {
    PyObject *v = SLOT(o, off);
    if (v == NULL) PyErr_Format(PyExc_AttributeError, "'%s' object has no attribute '%s'", Py_TYPE(o)->tp_name, name);
    return v;
}

static inline void set(PyObject *o, Py_ssize_t off, PyObject *v) { Py_XSETREF(SLOT(o, off), Py_NewRef(v)); }

/* An int slot as a C long long; -1 with an exception set on failure (checked by PyErr_Occurred). */
static inline long long iget(PyObject *o, Py_ssize_t off, const char *name) {
    PyObject *v = get(o, off, name);
    if (v == NULL) return -1;
    return PyLong_AsLongLong(v);
}

#define CHECK(x) do { if ((x) == -1 && PyErr_Occurred()) goto fail; } while (0)

static PyObject *walk(PyObject *self, PyObject *args) {
    PyObject *plan, *t_obj;
    int recheck;
    if (!PyArg_ParseTuple(args, "O!Op", &PyTuple_Type, &plan, &t_obj, &recheck)) return NULL;
    if (off_value < 0) {
        PyErr_SetString(PyExc_RuntimeError, "_pull_walk.init was not called");
        return NULL;
    }
    long long t = PyLong_AsLongLong(t_obj);
    if (t == -1 && PyErr_Occurred()) return NULL;
    Py_ssize_t n = PyTuple_GET_SIZE(plan);
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *e = PyTuple_GET_ITEM(plan, i);
        PyObject *o = PyTuple_GET_ITEM(e, 0), *fn = PyTuple_GET_ITEM(e, 1), *fed = PyTuple_GET_ITEM(e, 2);
        PyObject *pulled = PyTuple_GET_ITEM(e, 3), *constants = PyTuple_GET_ITEM(e, 4);
        long long ot = iget(o, off_time, "time");
        if (ot == -1 && PyErr_Occurred()) return NULL;
        if (t <= ot && (t < ot || !recheck)) continue;
        PyObject *old = Py_NewRef(get(o, off_time, "time"));
        set(o, off_time, t_obj);
        long long seen = iget(o, off_seen, "_seen");
        CHECK(seen);
        PyObject *always = get(o, off_always, "always");
        if (always == NULL) goto fail;
        int changed = seen < 0;
        if (!changed && t > ot) {
            int a = PyObject_IsTrue(always);
            if (a < 0) goto fail;
            changed = a;
        }
        /* inputs plugged into an output: Input.__call__ inlined; an output is current up to its time */
        Py_ssize_t nf = PyTuple_GET_SIZE(fed);
        for (Py_ssize_t k = 0; k < nf; k++) {
            PyObject *pair = PyTuple_GET_ITEM(fed, k);
            PyObject *d = PyTuple_GET_ITEM(pair, 0), *src = PyTuple_GET_ITEM(pair, 1);
            long long st = iget(src, off_time, "time");
            CHECK(st);
            if (t <= st) {
                PyObject *v = get(src, off_value, "value");
                if (v == NULL) goto fail;
                set(d, off_value, v);
            } else {
                PyObject *v = PyObject_CallOneArg(src, t_obj);
                if (v == NULL) goto fail;
                set(d, off_value, v);
                Py_DECREF(v);
            }
            PyObject *sv = get(src, off_version, "version");
            if (sv == NULL) goto fail;
            long long v = PyLong_AsLongLong(sv);
            CHECK(v);
            long long dv = iget(d, off_version, "version");
            CHECK(dv);
            if (v > dv) set(d, off_version, sv);
            else v = dv; /* (never below its own: a plug is a change) */
            if (v > seen) changed = 1;
        }
        Py_ssize_t np_ = PyTuple_GET_SIZE(pulled);
        for (Py_ssize_t k = 0; k < np_; k++) {
            PyObject *d = PyTuple_GET_ITEM(pulled, k);
            if (PyObject_TypeCheck(d, input_type)) {
                PyObject *src = get(d, off_source, "source");
                if (src == NULL) goto fail;
                if (src != Py_None) { /* an input plugged into an input: its own source may be newer */
                    Py_INCREF(src);
                    PyObject *v = PyObject_CallOneArg(src, t_obj);
                    if (v == NULL) { Py_DECREF(src); goto fail; }
                    set(d, off_value, v);
                    Py_DECREF(v);
                    PyObject *sv = get(src, off_version, "version");
                    if (sv == NULL) { Py_DECREF(src); goto fail; }
                    long long a = PyLong_AsLongLong(sv);
                    long long b = iget(d, off_version, "version");
                    if ((a == -1 || b == -1) && PyErr_Occurred()) { Py_DECREF(src); goto fail; }
                    if (a > b) set(d, off_version, sv);
                    Py_DECREF(src);
                } else { /* an input without a value when the plan was made: it raises if still so */
                    PyObject *v = PyObject_CallOneArg(d, t_obj);
                    if (v == NULL) goto fail;
                    Py_DECREF(v);
                }
            } else { /* an output outside the plan (its wiring changed during this pull) */
                long long dt_ = iget(d, off_time, "time");
                CHECK(dt_);
                if (t > dt_) {
                    PyObject *v = PyObject_CallOneArg(d, t_obj);
                    if (v == NULL) goto fail;
                    Py_DECREF(v);
                }
            }
            long long dv = iget(d, off_version, "version");
            CHECK(dv);
            if (dv > seen) changed = 1;
        }
        if (!changed) {
            Py_ssize_t nc = PyTuple_GET_SIZE(constants);
            for (Py_ssize_t k = 0; k < nc; k++) {
                long long dv = iget(PyTuple_GET_ITEM(constants, k), off_version, "version");
                CHECK(dv);
                if (dv > seen) { changed = 1; break; }
            }
        }
        if (changed && fn != Py_None) {
            PyObject *v = PyObject_CallOneArg(fn, t_obj);
            if (v == NULL) goto fail;
            set(o, off_value, v);
            Py_DECREF(v);
            PyObject *ver = PyIter_Next(versions);
            if (ver == NULL) {
                if (!PyErr_Occurred()) PyErr_SetString(PyExc_RuntimeError, "the version counter ended");
                goto fail;
            }
            set(o, off_version, ver);
            set(o, off_seen, ver);
            Py_DECREF(ver);
        } else {
            PyObject *v = get(o, off_value, "value");
            if (v == NULL) goto fail;
            if (v == Py_None && get(o, off_func, "_func") == Py_None) {
                /* no value and no function: the caller raises the SignalError (its message, its blame) */
                set(o, off_time, old);
                Py_DECREF(old);
                Py_XSETREF(failed, Py_NewRef(o));
                return PyLong_FromLong(1);
            }
        }
        Py_DECREF(old);
        continue;
    fail:
        {
            PyObject *et, *ev, *tb;
            PyErr_Fetch(&et, &ev, &tb);
            PyErr_NormalizeException(&et, &ev, &tb);
            set(o, off_time, old);
            Py_DECREF(old);
            Py_XSETREF(failed, Py_NewRef(o));
            /* the output named on the exception too (another thread's walk may fail before the caller reads
               failed()); an exception without a __dict__ keeps failed() alone */
            if (ev != NULL && PyObject_SetAttr(ev, s_failed_attr, o) < 0) PyErr_Clear();
            PyErr_Restore(et, ev, tb);
        }
        return NULL;
    }
    return PyLong_FromLong(0);
}

static PyObject *get_failed(PyObject *self, PyObject *noargs) {
    if (failed == NULL) Py_RETURN_NONE;
    return Py_NewRef(failed);
}

static PyMethodDef methods[] = {
    {"init", init, METH_VARARGS, "init(Output, Input, versions): the slots' offsets and the version counter"},
    {"walk", walk, METH_VARARGS, "walk(plan, t, recheck) -> 0, or 1 (an output without value or function)"},
    {"failed", get_failed, METH_NOARGS, "the output the last failed walk was bringing up to date"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_pull_walk", NULL, -1, methods};

PyMODINIT_FUNC PyInit__pull_walk(void) { return PyModule_Create(&module); }
