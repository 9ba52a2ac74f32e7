/* What the control layer's kernels share (included by hqp_kernel.c and bounds_kernel.c, found beside them; part
of their build key: sotshell/native.py): reading a numpy array's buffer, refused with a ValueError rather than
misread. */
#ifndef SOTSHELL_BUFFERS_H
#define SOTSHELL_BUFFERS_H
#define PY_SSIZE_T_CLEAN
#include <Python.h>

/* A C-contiguous buffer of float64 (fmt 'd') or int32 (fmt 'i') items, at least `need` of them, writable where
   asked: its data into *out and its length into *len (items); -1 with a ValueError else. */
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
    PyBuffer_Release(&view); /* (the caller keeps the array alive) */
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

#endif
