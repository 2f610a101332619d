/* rank1_lattice_core: a thin CPython module over the C library, Limited API
 * only (abi3, Python >= 3.11).  Arguments are parsed here, by keyword or by
 * position; the library runs with the GIL released, and every failure
 * becomes a Python exception.
 *
 * One range check per limit: the public API (rank1_lattice/core.py) checks
 * every parameter and names it, its range and the value given.  Below it,
 * this module adds checks only where the library assumes a value (aspect,
 * hexagonal_bound_sq's n, ring k <= MAX_K, m_max >= 1, a block's first
 * row) and otherwise lets the library refuse (R1_EINVAL), naming the
 * function's argument rules.
 *
 * Multi-phase initialisation (PEP 489): the module's one global, the
 * Cancelled exception, lives in the module state; each function reaches it
 * through the module it is called on. */
#define Py_LIMITED_API 0x030B0000
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdio.h>
#include <string.h>

#include "r1.h"

typedef struct {
    PyObject *cancelled;   /* rank1_lattice_core.Cancelled */
} module_state;

static module_state *state_of(PyObject *module)
{
    return (module_state *)PyModule_GetState(module);
}

static PyObject *from_i128(r1_i128 v)
{
    char text[48], *p = text + sizeof text - 1;
    r1_u128 mag = v < 0 ? -(r1_u128)v : (r1_u128)v;
    *p = '\0';
    do {
        *--p = (char)('0' + (int)(mag % 10));
        mag /= 10;
    } while (mag);
    if (v < 0)
        *--p = '-';
    return PyLong_FromString(p, NULL, 10);
}

/* The exception for a status; rules: what the call's arguments must be (for
 * R1_EINVAL, the library's refusal). */
static PyObject *raise_status(PyObject *module, r1_status s, const char *what, const char *rules)
{
    switch (s) {
    case R1_EGCD:
        PyErr_Format(PyExc_ValueError, "%s: gcd(g1, g2, n) must be 1 for an n-point rank-1 lattice", what);
        break;
    case R1_EOVERFLOW:
        PyErr_Format(PyExc_OverflowError,
                     "%s: squared norms would exceed 127 bits; use a smaller n or aspect", what);
        break;
    case R1_ECANCELLED:
        PyErr_SetString(state_of(module)->cancelled, "cancelled");
        break;
    case R1_ENOMEM:
        PyErr_NoMemory();
        break;
    case R1_EEMPTY:
        PyErr_Format(PyExc_ValueError, "%s: the search region holds no valid generator (increase k)", what);
        break;
    default:
        PyErr_Format(PyExc_ValueError, "%s: invalid arguments (%s)", what, rules ? rules : "see its docstring");
    }
    return NULL;
}

static bool check_range(long long v, long long lo, long long hi, const char *name)
{
    if (v < lo || v > hi) {
        PyErr_Format(PyExc_ValueError, "%s must be in %lld..%lld, got %lld", name, lo, hi, v);
        return false;
    }
    return true;
}

/* The library's own aspect check (r1_norm_init), named. */
static bool make_norm(r1_norm *w, long long x, long long y)
{
    if (!r1_norm_init(w, x, y)) {
        PyErr_Format(PyExc_ValueError, "aspect x, y must each be in 1..%d, got %lld, %lld", R1_MAX_ASPECT, x, y);
        return false;
    }
    return true;
}

/* An optional writable int64[3] control buffer, held for the call. */
typedef struct { Py_buffer view; bool held; } control_hold;

static bool get_control(PyObject *obj, control_hold *hold, r1_control *out)
{
    hold->held = false;
    *out = NULL;
    if (obj == Py_None)
        return true;
    if (PyObject_GetBuffer(obj, &hold->view, PyBUF_WRITABLE | PyBUF_FORMAT | PyBUF_C_CONTIGUOUS) < 0)
        return false;
    hold->held = true;
    if (hold->view.itemsize != 8 || hold->view.len < 24 ||
        !(hold->view.format && (strcmp(hold->view.format, "q") == 0 || strcmp(hold->view.format, "l") == 0))) {
        PyBuffer_Release(&hold->view);
        hold->held = false;
        PyErr_SetString(PyExc_TypeError, "control must be a writable int64 buffer of at least 3 items");
        return false;
    }
    *out = (r1_control)hold->view.buf;
    return true;
}

static void release_control(control_hold *hold)
{
    if (hold->held)
        PyBuffer_Release(&hold->view);
}

static PyObject *basis_tuple(const r1_basis *b)
{
    return Py_BuildValue("(LLLL)", (long long)b->b1.p, (long long)b->b1.q,
                         (long long)b->b2.p, (long long)b->b2.q);
}

static PyObject *lattice_tuple(const r1_result *r)
{
    PyObject *sq = from_i128(r->min_dist_sq), *basis = basis_tuple(&r->basis);
    PyObject *t = sq && basis ? Py_BuildValue("(LLOO)", (long long)r->g.p, (long long)r->g.q, sq, basis) : NULL;
    Py_XDECREF(sq);
    Py_XDECREF(basis);
    return t;
}

static PyObject *py_hexagonal_bound_sq(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"n", "x", "y", NULL};
    long long n, x, y;
    r1_norm w;
    (void)self;
    /* the library's formula assumes n >= 1 */
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "LLL", keywords, &n, &x, &y) || !check_range(n, 1, INT64_MAX, "n") ||
        !make_norm(&w, x, y))
        return NULL;
    return from_i128(r1_hexagonal_bound_sq(n, x, y));
}

static PyObject *py_min_dist(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"n", "g1", "g2", "x", "y", NULL};
    long long n, g1, g2, x, y;
    r1_norm w;
    r1_basis basis;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "LLLLL", keywords, &n, &g1, &g2, &x, &y) || !make_norm(&w, x, y))
        return NULL;
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_min_dist(&w, n, (r1_vec){g1, g2}, &basis);
    Py_END_ALLOW_THREADS
    if (s != R1_OK)
        return raise_status(self, s, "min_dist", "n >= 1");
    PyObject *sq = from_i128(basis.norm1), *b = basis_tuple(&basis);
    PyObject *t = sq && b ? Py_BuildValue("(OO)", sq, b) : NULL;
    Py_XDECREF(sq);
    Py_XDECREF(b);
    return t;
}

static PyObject *py_reduce(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"p1", "q1", "p2", "q2", "x", "y", NULL};
    long long p1, q1, p2, q2, x, y;
    r1_norm w;
    r1_basis basis;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "LLLLLL", keywords, &p1, &q1, &p2, &q2, &x, &y) ||
        !make_norm(&w, x, y))
        return NULL;
    r1_status s = r1_reduce(&w, (r1_vec){p1, q1}, (r1_vec){p2, q2}, &basis);
    if (s != R1_OK)
        return raise_status(self, s, "reduce", "the basis must hold two independent vectors");
    PyObject *sq = from_i128(basis.norm1), *b = basis_tuple(&basis);
    PyObject *t = sq && b ? Py_BuildValue("(OO)", sq, b) : NULL;
    Py_XDECREF(sq);
    Py_XDECREF(b);
    return t;
}

static bool parse_method(const char *name, const char *const *names, int count, int *out, const char *param)
{
    for (int i = 0; i < count; i++)
        if (strcmp(name, names[i]) == 0) {
            *out = i;
            return true;
        }
    PyErr_Format(PyExc_ValueError, "%s must be one of the known methods, got '%s'", param, name);
    return false;
}

static const char *const search_names[] = {"exact", "ring", "korobov", "exhaustive"};

/* The ring search's work grows with k, and the library takes any k >= 1. */
static bool check_ring_k(int method, long long k)
{
    return method != R1_RING || k < 1 || check_range(k, 1, R1_MAX_K, "k");
}

/* The library clamps the thread count to 1..R1_MAX_THREADS; an int holds that. */
static int thread_count(long long threads)
{
    return threads < 1 ? 1 : threads > R1_MAX_THREADS ? R1_MAX_THREADS : (int)threads;
}

static PyObject *py_search(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"n", "method", "k", "x", "y", "control", "threads", "reference", NULL};
    long long n, k, x, y, threads = 1;
    const char *method_name;
    PyObject *control_obj;
    int method, reference = 0;
    r1_norm w;
    r1_result result;
    control_hold hold;
    r1_control control;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "LsLLLO|Lp", keywords, &n, &method_name, &k, &x, &y, &control_obj,
                                     &threads, &reference) ||
        !parse_method(method_name, search_names, 4, &method, "method") || !check_ring_k(method, k) ||
        !make_norm(&w, x, y) || !get_control(control_obj, &hold, &control))
        return NULL;
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_search_ex((r1_method)method, n, k, &w, thread_count(threads), reference, control, &result);
    Py_END_ALLOW_THREADS
    release_control(&hold);
    return s != R1_OK ? raise_status(self, s, "search", "n >= 1") : lattice_tuple(&result);
}

static PyObject *py_anisotropic_search(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"n", "dx", "dy", "width", "x", "y", "method", "control", NULL};
    static const char *const names[] = {"fast", "exhaustive"};
    long long n, x, y;
    double dx, dy, width;
    const char *method_name;
    PyObject *control_obj;
    int method;
    r1_norm w;
    r1_aniso_result result;
    control_hold hold;
    r1_control control;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "LdddLLsO", keywords, &n, &dx, &dy, &width, &x, &y, &method_name,
                                     &control_obj) ||
        !parse_method(method_name, names, 2, &method, "method") || !make_norm(&w, x, y) ||
        !get_control(control_obj, &hold, &control))
        return NULL;
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_anisotropic_search(method == 1, n, dx, dy, width, &w, control, &result);
    Py_END_ALLOW_THREADS
    release_control(&hold);
    if (s != R1_OK)
        return raise_status(self, s, "anisotropic_search",
                            "n >= 1, width in [0, 1], (dx, dy) finite and nonzero");
    PyObject *sq = from_i128(result.lattice.min_dist_sq), *basis = basis_tuple(&result.lattice.basis);
    PyObject *op = from_i128(result.omega_p), *oq = from_i128(result.omega_q);
    PyObject *t = NULL;
    if (sq && basis && op && oq)
        t = Py_BuildValue("(LLOO(OO)dd)", (long long)result.lattice.g.p, (long long)result.lattice.g.q,
                          sq, basis, op, oq, result.w_l, result.similarity);
    Py_XDECREF(sq);
    Py_XDECREF(basis);
    Py_XDECREF(op);
    Py_XDECREF(oq);
    return t;
}

/* m for the library, which refuses anything outside 0..62 */
static int clamp_int(long long m)
{
    return m < -1 ? -1 : m > R1_MAX_M + 1 ? R1_MAX_M + 1 : (int)m;
}

static PyObject *py_sequence_search(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"base", "m_min", "m_max", "method", "k", "has_initial", "g1", "g2", "control", NULL};
    static const char *const names[] = {"initial", "restricted", "exhaustive"};
    long long base, m_min, m_max, k, g1, g2;
    int has_initial, method;
    const char *method_name;
    PyObject *control_obj;
    control_hold hold;
    r1_control control;
    r1_vec g, initial;
    r1_i128 d[64];
    /* the library takes m_max = 0 and any k >= 1: the module does not */
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "LLLsLpLLO", keywords, &base, &m_min, &m_max, &method_name, &k,
                                     &has_initial, &g1, &g2, &control_obj) ||
        (m_max < 1 && !check_range(m_max, 1, R1_MAX_M, "m_max")) || (k > R1_MAX_K && !check_range(k, 1, R1_MAX_K, "k")) ||
        !parse_method(method_name, names, 3, &method, "method") || !get_control(control_obj, &hold, &control))
        return NULL;
    initial = (r1_vec){g1, g2};
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_sequence_search((r1_seq_method)method, base, clamp_int(m_min), clamp_int(m_max), k,
                           has_initial ? &initial : NULL, control, &g, d);
    Py_END_ALLOW_THREADS
    release_control(&hold);
    if (s != R1_OK)
        return raise_status(self, s, s == R1_EOVERFLOW ? "sequence_search: base**m_max" : "sequence_search",
                            "base >= 2, 0 <= m_min <= m_max <= 62, k >= 1");
    PyObject *list = PyList_New(m_max - m_min + 1);
    if (!list)
        return NULL;
    for (long long m = m_min; m <= m_max; m++) {
        PyObject *item = from_i128(d[m - m_min]);
        if (!item || PyList_SetItem(list, m - m_min, item) < 0) {
            Py_DECREF(list);
            return NULL;
        }
    }
    PyObject *t = Py_BuildValue("(LLO)", (long long)g.p, (long long)g.q, list);
    Py_DECREF(list);
    return t;
}

/* A writable C-contiguous float64 or float32 buffer of `rows` × 2 items. */
static bool get_points_buffer(PyObject *obj, Py_buffer *view, long long *rows, bool *is_double)
{
    if (PyObject_GetBuffer(obj, view, PyBUF_WRITABLE | PyBUF_FORMAT | PyBUF_C_CONTIGUOUS) < 0)
        return false;
    *is_double = view->itemsize == 8 && view->format && strcmp(view->format, "d") == 0;
    bool is_float = view->itemsize == 4 && view->format && strcmp(view->format, "f") == 0;
    if ((!*is_double && !is_float) || view->len % (2 * view->itemsize) != 0) {
        PyBuffer_Release(view);
        PyErr_SetString(PyExc_TypeError, "out must be a writable contiguous float64 or float32 array of shape (count, 2)");
        return false;
    }
    *rows = view->len / (2 * view->itemsize);
    return true;
}

/* fill_points(n, g1, g2, out[, first]): without first, out holds all n
 * points; with it, the rows first .. first + len(out) - 1 (a block). */
static PyObject *py_fill_points(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"n", "g1", "g2", "out", "first", NULL};
    long long n, g1, g2, rows, first = -1;
    PyObject *out;
    Py_buffer view;
    bool is_double;
    /* n and first size the block against the buffer: checked here */
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "LLLO|L", keywords, &n, &g1, &g2, &out, &first) ||
        !check_range(n, 1, INT64_MAX, "n") || (first != -1 && !check_range(first, 0, n, "first")) ||
        !get_points_buffer(out, &view, &rows, &is_double))
        return NULL;
    if (first == -1 ? rows != n : rows > n - first) {
        PyBuffer_Release(&view);
        return first == -1 ? PyErr_Format(PyExc_ValueError, "out must have n = %lld rows, got %lld", n, rows)
                           : PyErr_Format(PyExc_ValueError, "out must have at most n - first = %lld rows, got %lld",
                                          n - first, rows);
    }
    if (!is_double && n > R1_FLOAT32_MAX_POINTS) {
        PyBuffer_Release(&view);
        return PyErr_Format(PyExc_ValueError, "float32 cannot keep n = %lld coordinates distinct (n > 2^24)", n);
    }
    if (first == -1)
        first = 0;
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = is_double ? r1_fill_points_f64(n, (r1_vec){g1, g2}, first, rows, view.buf)
                  : r1_fill_points_f32(n, (r1_vec){g1, g2}, first, rows, view.buf);
    Py_END_ALLOW_THREADS
    PyBuffer_Release(&view);
    if (s != R1_OK)
        return raise_status(self, s, "points", "n >= 1");
    Py_RETURN_NONE;
}

/* fill_sequence_points(base, g1, g2, out[, first]): the points first ..
 * first + len(out) - 1 of the sequence (first defaults to 0). */
static PyObject *py_fill_sequence_points(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"base", "g1", "g2", "out", "first", NULL};
    long long base, g1, g2, rows, first = 0;
    PyObject *out;
    Py_buffer view;
    bool is_double;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "LLLO|L", keywords, &base, &g1, &g2, &out, &first) ||
        !check_range(first, 0, INT64_MAX, "first") || !get_points_buffer(out, &view, &rows, &is_double))
        return NULL;
    if (rows > INT64_MAX - first) {
        PyBuffer_Release(&view);
        return PyErr_Format(PyExc_ValueError, "first + len(out) must be at most 2^63 - 1, got first = %lld", first);
    }
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_fill_sequence_points(base, (r1_vec){g1, g2}, first, rows, is_double ? view.buf : NULL,
                                is_double ? NULL : view.buf);
    Py_END_ALLOW_THREADS
    PyBuffer_Release(&view);
    if (s == R1_EINVAL && base >= 2)
        return PyErr_Format(PyExc_ValueError, "float32 cannot keep base^M > 2^24 coordinates distinct; use float64");
    if (s != R1_OK)
        return raise_status(self, s, "sequence_points", "base >= 2");
    Py_RETURN_NONE;
}

/* The buffer's items are `itemsize` bytes in one of the struct formats
 * (a byte-order prefix of native order allowed). */
static bool has_format(const Py_buffer *view, Py_ssize_t itemsize, const char *formats)
{
    const char *f = view->format ? view->format : "B";
    if (*f == '<' || *f == '=' || *f == '@')
        f++;
    return view->itemsize == itemsize && strlen(f) == 1 && strchr(formats, *f);
}

/* A C-contiguous buffer of items of `itemsize` bytes in one of the formats;
 * *count: how many. */
static bool get_array(PyObject *obj, Py_buffer *view, Py_ssize_t itemsize, bool writable, const char *formats,
                      const char *name, Py_ssize_t *count)
{
    if (PyObject_GetBuffer(obj, view, (writable ? PyBUF_WRITABLE : 0) | PyBUF_FORMAT | PyBUF_C_CONTIGUOUS) < 0)
        return false;
    if (!has_format(view, itemsize, formats)) {
        PyBuffer_Release(view);
        PyErr_Format(PyExc_TypeError, "%s must be a contiguous%s buffer of %zd-byte items ('%s')", name,
                     writable ? " writable" : "", itemsize, formats);
        return false;
    }
    *count = view->len / itemsize;
    return true;
}

/* Buffers taken one after another and released together: hold() takes one
 * more (see get_array), release_held() lets every one go. */
typedef struct {
    Py_buffer view[12];
    int count;
} held_buffers;

static bool hold(held_buffers *held, PyObject *obj, Py_ssize_t itemsize, bool writable, const char *formats,
                 const char *name, Py_ssize_t *count, void **buf)
{
    if (!get_array(obj, &held->view[held->count], itemsize, writable, formats, name, count))
        return false;
    *buf = held->view[held->count++].buf;
    return true;
}

static void release_held(held_buffers *held)
{
    while (held->count > 0)
        PyBuffer_Release(&held->view[--held->count]);
}

/* The end of a call over held buffers: they are released; None for R1_OK, else
 * NULL with the error set (the caller's message for R1_EINVAL, raise_status's
 * for the others). */
static PyObject *held_result(PyObject *self, held_buffers *held, r1_status s, const char *what)
{
    release_held(held);
    if (s == R1_OK)
        Py_RETURN_NONE;
    if (s != R1_EINVAL)
        raise_status(self, s, what, NULL);
    return NULL;
}

/* uv_locate(params, cells, side_u, side_v, frame, queries, tolerance, found, bary) */
static PyObject *py_uv_locate(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"params", "cells", "side_u", "side_v", "frame", "queries", "tolerance", "found",
                               "bary", NULL};
    PyObject *params, *cells, *frame, *queries, *found, *bary;
    long long side_u, side_v;
    double tolerance;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOLLOOdOO", keywords, &params, &cells, &side_u, &side_v,
                                     &frame, &queries, &tolerance, &found, &bary))
        return NULL;
    held_buffers held = {.count = 0};
    Py_ssize_t param_count, cell_count, frame_count, coordinates, found_count, bary_count;
    void *pv, *cv, *fv, *qv, *ov, *bv;
    if (!hold(&held, params, 8, false, "d", "params", &param_count, &pv) ||
        !hold(&held, cells, 8, false, "ql", "cells", &cell_count, &cv) ||
        !hold(&held, frame, 8, false, "d", "frame", &frame_count, &fv) ||
        !hold(&held, queries, 8, false, "d", "queries", &coordinates, &qv) ||
        !hold(&held, found, 8, true, "ql", "found", &found_count, &ov) ||
        !hold(&held, bary, 8, true, "d", "bary", &bary_count, &bv))
        goto failed;
    Py_ssize_t triangles = param_count / 6;
    if (param_count % 6 || cell_count != 4 * triangles || frame_count != 4 || coordinates != 2 * found_count ||
        bary_count != 3 * found_count) {
        PyErr_Format(PyExc_ValueError, "uv_locate: params must hold 6 and cells 4 items per triangle (%zd and %zd "
                     "items), frame 4 (%zd), queries 2 and bary 3 per found item (%zd, %zd and %zd)", param_count,
                     cell_count, frame_count, coordinates, bary_count, found_count);
        goto failed;
    }
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_uv_locate((size_t)triangles, pv, cv, side_u, side_v, fv, (size_t)found_count, qv, tolerance, ov, bv);
    Py_END_ALLOW_THREADS
    if (s == R1_EINVAL)
        PyErr_Format(PyExc_ValueError, "uv_locate: the grid must have 1..2^26 cells (got %lld x %lld), every "
                     "triangle's cells inside it and in order, fewer than 2^31 - 1 triangles, and a finite "
                     "tolerance >= 0", side_u, side_v);
    return held_result(self, &held, s, "uv_locate");
failed:
    release_held(&held);
    return NULL;
}

/* spatial_order(points, bits, order) */
static PyObject *py_spatial_order(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"points", "bits", "order", NULL};
    PyObject *points, *order;
    int bits;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OiO", keywords, &points, &bits, &order))
        return NULL;
    held_buffers held = {.count = 0};
    Py_ssize_t coordinates, count;
    void *xyz, *out;
    if (!hold(&held, points, 8, false, "d", "points", &coordinates, &xyz) ||
        !hold(&held, order, 8, true, "ql", "order", &count, &out))
        goto failed;
    if (coordinates != 3 * count) {
        PyErr_Format(PyExc_ValueError, "spatial_order: points must hold 3 coordinates per order item (%zd for %zd)",
                     coordinates, count);
        goto failed;
    }
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_spatial_order((size_t)count, xyz, bits, out);
    Py_END_ALLOW_THREADS
    if (s == R1_EINVAL)
        PyErr_Format(PyExc_ValueError, "spatial_order: bits must be in 1..21 (got %d), and every coordinate "
                     "and each axis's extent finite", bits);
    return held_result(self, &held, s, "spatial_order");
failed:
    release_held(&held);
    return NULL;
}

/* area_place(cumulative, area, order, last, corners, points, triangle, bary, xyz=None) */
static PyObject *py_area_place(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"cumulative", "area", "order", "last", "corners", "points", "triangle", "bary",
                               "xyz", NULL};
    PyObject *cumulative, *area, *order, *corners, *points, *triangle, *bary, *xyz = Py_None;
    Py_ssize_t last;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOnOOOO|O", keywords, &cumulative, &area, &order, &last,
                                     &corners, &points, &triangle, &bary, &xyz))
        return NULL;
    held_buffers held = {.count = 0};
    Py_ssize_t triangles, areas, orders, corner_count, coordinates, placed, bary_count, xyz_count = 0;
    void *cv, *av, *ov, *kv, *pv, *tv, *bv, *xv = NULL;
    if (!hold(&held, cumulative, 8, false, "d", "cumulative", &triangles, &cv) ||
        !hold(&held, area, 8, false, "d", "area", &areas, &av) ||
        !hold(&held, order, 8, false, "ql", "order", &orders, &ov) ||
        !hold(&held, corners, 8, false, "d", "corners", &corner_count, &kv) ||
        !hold(&held, points, 8, false, "d", "points", &coordinates, &pv) ||
        !hold(&held, triangle, 8, true, "ql", "triangle", &placed, &tv) ||
        !hold(&held, bary, 8, true, "d", "bary", &bary_count, &bv) ||
        (xyz != Py_None && !hold(&held, xyz, 8, true, "d", "xyz", &xyz_count, &xv)))
        goto failed;
    if (areas != triangles || orders != triangles || corner_count != 9 * triangles || coordinates != 2 * placed ||
        bary_count != 3 * placed || (xv && xyz_count != 3 * placed)) {
        PyErr_Format(PyExc_ValueError, "area_place: area and order must hold 1 and corners 9 items per cumulative "
                     "item (%zd, %zd and %zd for %zd), points 2, bary 3 and xyz 3 per triangle item (%zd, %zd and "
                     "%zd for %zd)", areas, orders, corner_count, triangles, coordinates, bary_count, xyz_count,
                     placed);
        goto failed;
    }
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_area_place((size_t)triangles, cv, av, ov, last < 0 ? (size_t)triangles : (size_t)last, kv,
                      (size_t)placed, pv, tv, bv, xv);
    Py_END_ALLOW_THREADS
    if (s == R1_EINVAL)
        PyErr_Format(PyExc_ValueError, "area_place: there must be a triangle, last (%zd) in 0..%zd with area > 0, "
                     "and every order item in 0..%zd", last, triangles - 1, triangles - 1);
    return held_result(self, &held, s, "area_place");
failed:
    release_held(&held);
    return NULL;
}

/* tile_place(corners, chart, frames, inverse, tolerance, first, counts, triangle, bary, xyz): counts
 * (one per triangle) when it is not None, else the points into triangle, bary and xyz */
static PyObject *py_tile_place(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"corners", "chart", "frames", "inverse", "tolerance", "first", "counts", "triangle",
                               "bary", "xyz", NULL};
    PyObject *corners, *chart, *frames, *inverse, *counts, *triangle, *bary, *xyz;
    double tolerance;
    long long first;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOdLOOOO", keywords, &corners, &chart, &frames, &inverse,
                                     &tolerance, &first, &counts, &triangle, &bary, &xyz))
        return NULL;
    held_buffers held = {.count = 0};
    Py_ssize_t corner_count, chart_count, frame_count, inverse_count, count_count = 0, placed = 0, bary_count = 0,
               xyz_count = 0;
    void *kv, *cv, *fv, *iv, *nv = NULL, *tv = NULL, *bv = NULL, *xv = NULL;
    bool counting = counts != Py_None;
    if (!hold(&held, corners, 8, false, "d", "corners", &corner_count, &kv) ||
        !hold(&held, chart, 8, false, "ql", "chart", &chart_count, &cv) ||
        !hold(&held, frames, 8, false, "d", "frames", &frame_count, &fv) ||
        !hold(&held, inverse, 8, false, "d", "inverse", &inverse_count, &iv) ||
        (counting && !hold(&held, counts, 8, true, "ql", "counts", &count_count, &nv)) ||
        (!counting && (!hold(&held, triangle, 8, true, "ql", "triangle", &placed, &tv) ||
                       !hold(&held, bary, 8, true, "d", "bary", &bary_count, &bv) ||
                       !hold(&held, xyz, 8, true, "d", "xyz", &xyz_count, &xv))))
        goto failed;
    if (corner_count != 9 * chart_count || frame_count % 6 || inverse_count != 4 ||
        (counting && count_count != chart_count) || (!counting && (bary_count != 3 * placed || xyz_count != 3 * placed))) {
        PyErr_Format(PyExc_ValueError, "tile_place: corners must hold 9 items per chart item (%zd for %zd), frames 6 "
                     "per chart (%zd), inverse 4 (%zd), counts 1 per triangle (%zd), bary and xyz 3 per triangle "
                     "item (%zd and %zd for %zd)", corner_count, chart_count, frame_count, inverse_count, count_count,
                     bary_count, xyz_count, placed);
        goto failed;
    }
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_tile_place((size_t)chart_count, kv, cv, (size_t)(frame_count / 6), fv, iv, tolerance, first, nv,
                      (size_t)placed, tv, bv, xv);
    Py_END_ALLOW_THREADS
    if (s == R1_EINVAL)
        PyErr_Format(PyExc_ValueError, "tile_place: every chart item must be in 0..%zd, the tolerance in [0, 1), "
                     "every coordinate and the inverse finite, no triangle more than 1e9 lattice rows or steps "
                     "across, and the output exactly as long as the points", frame_count / 6 - 1);
    return held_result(self, &held, s, "tile_place");
failed:
    release_held(&held);
    return NULL;
}

/* dart_throw(positions, visit, radius, taken, first=None, control=None) */
static PyObject *py_dart_throw(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"positions", "visit", "radius", "taken", "first", "control", NULL};
    PyObject *positions, *visit, *taken, *first = Py_None, *control_obj = Py_None;
    double radius;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOdO|OO", keywords, &positions, &visit, &radius, &taken,
                                     &first, &control_obj))
        return NULL;
    held_buffers held = {.count = 0};
    Py_ssize_t coordinates, visits, taken_count, first_count;
    void *pv, *vv, *tv, *fv = NULL;
    if (!hold(&held, positions, 8, false, "d", "positions", &coordinates, &pv))
        goto failed;
    Py_ssize_t count = coordinates / 3;
    if (coordinates % 3 != 0) {
        PyErr_Format(PyExc_ValueError, "positions must hold count x 3 coordinates, got %zd", coordinates);
        goto failed;
    }
    if (!hold(&held, visit, 8, false, "ql", "visit", &visits, &vv) ||
        !hold(&held, taken, 1, true, "?Bb", "taken", &taken_count, &tv))
        goto failed;
    if (taken_count != count) {
        PyErr_Format(PyExc_ValueError, "taken must have count = %zd items, got %zd", count, taken_count);
        goto failed;
    }
    if (first != Py_None) {
        if (!hold(&held, first, 1, false, "?Bb", "first", &first_count, &fv))
            goto failed;
        if (first_count != count) {
            PyErr_Format(PyExc_ValueError, "first must have count = %zd items, got %zd", count, first_count);
            goto failed;
        }
    }
    control_hold hold_c;
    r1_control control;
    if (!get_control(control_obj, &hold_c, &control))
        goto failed;
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_dart_throw((size_t)count, pv, vv, (size_t)visits, fv, radius, control, tv);
    Py_END_ALLOW_THREADS
    release_control(&hold_c);
    if (s == R1_EINVAL)
        PyErr_Format(PyExc_ValueError, "dart_throw: radius must be finite and > 0, every visit in 0..%zd, and the "
                     "darts fewer than 2^31 - 1, finite and at most 2^25 - 4 radii across on each axis", count - 1);
    return held_result(self, &held, s, "dart_throw");
failed:
    release_held(&held);
    return NULL;
}

/* A C-contiguous buffer of `count` 8-byte items of one of the formats
 * (numpy's int64 is "l", array('q') is "q"). */
static bool get_items(PyObject *obj, Py_buffer *view, Py_ssize_t count, bool writable,
                      const char *formats, const char *name)
{
    if (PyObject_GetBuffer(obj, view, (writable ? PyBUF_WRITABLE : 0) | PyBUF_FORMAT | PyBUF_C_CONTIGUOUS) < 0)
        return false;
    if (!has_format(view, 8, formats) || view->len != 8 * count) {
        PyBuffer_Release(view);
        PyErr_Format(PyExc_TypeError, "%s must be a contiguous buffer of %zd 8-byte items ('%s')",
                     name, count, formats);
        return false;
    }
    return true;
}

/* The n of a batch: an int64 buffer, or a range, whose items are written
 * here (a range made into an array in Python costs a twentieth of a small
 * batch: one argument parse per item). */
typedef struct {
    Py_buffer view;
    r1_i64 *owned;          /* the range's items; NULL: view holds them */
    const r1_i64 *items;
} batch_ns;

static bool get_batch_ns(PyObject *obj, Py_ssize_t count, batch_ns *out)
{
    out->owned = NULL;
    if (!PyObject_TypeCheck(obj, &PyRange_Type)) {
        if (!get_items(obj, &out->view, count, false, "ql", "n"))
            return false;
        out->items = out->view.buf;
        return true;
    }
    PyObject *start = PyObject_GetAttrString(obj, "start"), *step = PyObject_GetAttrString(obj, "step");
    long long first = start ? PyLong_AsLongLong(start) : -1, stride = step ? PyLong_AsLongLong(step) : -1;
    Py_XDECREF(start);
    Py_XDECREF(step);
    Py_ssize_t length = PyErr_Occurred() ? -1 : PyObject_Length(obj);
    if (length < 0)
        return false;
    if (length != count) {
        PyErr_Format(PyExc_TypeError, "n must be a range of %zd items, got %zd", count, length);
        return false;
    }
    r1_i64 *items = PyMem_Malloc(count ? (size_t)count * sizeof *items : 1);
    if (!items) {
        PyErr_NoMemory();
        return false;
    }
    for (Py_ssize_t i = 0; i < count; i++)
        if (__builtin_mul_overflow((r1_i64)i, stride, &items[i]) ||
            __builtin_add_overflow(items[i], first, &items[i])) {
            PyMem_Free(items);
            PyErr_Format(PyExc_OverflowError, "n[%zd] does not fit in 64 bits", i);
            return false;
        }
    out->owned = items;
    out->items = items;
    return true;
}

static void release_batch_ns(batch_ns *ns)
{
    if (ns->owned)
        PyMem_Free(ns->owned);
    else
        PyBuffer_Release(&ns->view);
}

/* Every n of a batch is at least 1; otherwise ValueError naming the first bad item. */
static bool check_ns(const r1_i64 *ns, Py_ssize_t count)
{
    for (Py_ssize_t i = 0; i < count; i++)
        if (ns[i] < 1) {
            PyErr_Format(PyExc_ValueError, "n[%zd] must be in 1..%lld, got %lld", i, (long long)INT64_MAX,
                         (long long)ns[i]);
            return false;
        }
    return true;
}

static PyObject *batch_error(PyObject *module, r1_status s, size_t failed, const char *what)
{
    if (s == R1_ECANCELLED)
        return raise_status(module, s, what, NULL);
    char text[96];
    snprintf(text, sizeof text, "%s: item %zu", what, failed);
    return raise_status(module, s, text, "n >= 1");
}

static PyObject *py_min_dist_many(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"n", "n_count", "g", "count", "x", "y", "threads", "sq_hi", "sq_lo", "basis",
                               "control", NULL};
    PyObject *n_obj, *g_obj, *hi_obj, *lo_obj, *basis_obj, *control_obj;
    Py_ssize_t n_count, count;
    long long x, y, threads;
    r1_norm w;
    control_hold hold;
    r1_control control;
    Py_buffer nv, gv, hv, lv, bv;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OnOnLLLOOOO", keywords, &n_obj, &n_count, &g_obj, &count, &x, &y,
                                     &threads, &hi_obj, &lo_obj, &basis_obj, &control_obj) ||
        !make_norm(&w, x, y))
        return NULL;
    if (count < 0 || (n_count != 1 && n_count != count))
        return PyErr_Format(PyExc_ValueError, "n must be one value or one per generator");
    if (!get_items(n_obj, &nv, n_count, false, "ql", "n"))
        return NULL;
    int held = 1;
    bool ok = get_items(g_obj, &gv, 2 * count, false, "ql", "g") && ++held &&
              get_items(hi_obj, &hv, count, true, "ql", "sq_hi") && ++held &&
              get_items(lo_obj, &lv, count, true, "QL", "sq_lo") && ++held &&
              get_items(basis_obj, &bv, 4 * count, true, "ql", "basis") && ++held &&
              get_control(control_obj, &hold, &control);
    PyObject *result = NULL;
    if (ok) {
        const r1_i64 *ns = nv.buf;
        if (check_ns(ns, n_count)) {
            size_t failed = 0;
            r1_status s;
            Py_BEGIN_ALLOW_THREADS
            s = r1_min_dist_many(&w, ns, (size_t)n_count, gv.buf, (size_t)count, thread_count(threads), control,
                                 hv.buf, lv.buf, bv.buf, &failed);
            Py_END_ALLOW_THREADS
            if (s == R1_OK) {
                result = Py_None;
                Py_INCREF(result);
            } else {
                batch_error(self, s, failed, "min_dist_many");
            }
        }
        release_control(&hold);
    }
    Py_buffer *views[] = {&nv, &gv, &hv, &lv, &bv};
    for (int i = 0; i < held && i < 5; i++)
        PyBuffer_Release(views[i]);
    return result;
}

/* λ1² >= 0 as a Python int: the machine word where it fits. */
static PyObject *from_halves(r1_i64 hi, uint64_t lo)
{
    return hi == 0 ? PyLong_FromUnsignedLongLong(lo) : from_i128((r1_i128)(((r1_u128)hi << 64) | lo));
}

/* search_many makes the records of at least this many finished items at a
 * time: fewer wake-ups of the waiting caller (each a context switch) */
#define WAIT_ITEMS 1024

/* (a, b), taking both references (NULL if either is) */
static PyObject *pair_of(PyObject *a, PyObject *b)
{
    PyObject *t = a && b ? PyTuple_New(2) : NULL;
    if (!t) {
        Py_XDECREF(a);
        Py_XDECREF(b);
        return NULL;
    }
    PyTuple_SetItem(t, 0, a);
    PyTuple_SetItem(t, 1, b);
    return t;
}

static PyObject *int_pair(r1_i64 a, r1_i64 b)
{
    return pair_of(PyLong_FromLongLong(a), PyLong_FromLongLong(b));
}

/* How the records of a batch are made: cls (SearchResult) instances made
 * without its __init__: tp_alloc is what object.__new__(cls) calls, and each
 * field is set as object.__setattr__ sets it (the record refuses assignment
 * through its own __setattr__).  A field that is a slot is set through its
 * descriptor's setter, found once per batch rather than once per record.
 * names: the fields n, g, min_dist_sq, basis, aspect, method, k, seconds in
 * that order; shared: aspect, method, k. */
typedef struct {
    PyObject *cls, *names, *shared[3];
    allocfunc alloc;
    PyObject *descr[8];     /* owned; NULL: set by name */
    descrsetfunc set[8];
} record_maker;

static bool record_maker_init(record_maker *m, PyObject *cls, PyObject *names, PyObject *const shared[3])
{
    *m = (record_maker){.cls = cls, .names = names, .shared = {shared[0], shared[1], shared[2]}};
    m->alloc = (allocfunc)PyType_GetSlot((PyTypeObject *)cls, Py_tp_alloc);
    for (int i = 0; i < 8; i++) {
        PyObject *d = PyObject_GetAttr(cls, PyTuple_GetItem(names, i));
        descrsetfunc set = d ? (descrsetfunc)PyType_GetSlot(Py_TYPE(d), Py_tp_descr_set) : NULL;
        PyErr_Clear();      /* no such class attribute: the field is set by name */
        if (set) {
            m->descr[i] = d;
            m->set[i] = set;
        } else {
            Py_XDECREF(d);
        }
    }
    return m->alloc != NULL;
}

static void record_maker_clear(record_maker *m)
{
    for (int i = 0; i < 8; i++)
        Py_CLEAR(m->descr[i]);
}

static PyObject *search_record(const record_maker *m, r1_i64 n, const r1_i64 *g, r1_i64 sq_hi, uint64_t sq_lo,
                               const r1_i64 *b, double seconds)
{
    PyObject *values[8] = {
        PyLong_FromLongLong(n), int_pair(g[0], g[1]), from_halves(sq_hi, sq_lo),
        pair_of(int_pair(b[0], b[1]), int_pair(b[2], b[3])), m->shared[0], m->shared[1], m->shared[2],
        PyFloat_FromDouble(seconds)};
    for (int i = 4; i < 7; i++)
        Py_INCREF(values[i]);
    PyObject *record = values[0] && values[1] && values[2] && values[3] && values[7]
                           ? m->alloc((PyTypeObject *)m->cls, 0) : NULL;
    for (int i = 0; i < 8 && record; i++)
        if ((m->set[i] ? m->set[i](m->descr[i], record, values[i])
                       : PyObject_GenericSetAttr(record, PyTuple_GetItem(m->names, i), values[i])) < 0)
            Py_CLEAR(record);
    for (int i = 0; i < 8; i++)
        Py_XDECREF(values[i]);
    return record;
}

/* Records [first, last) of a batch into list (see record_maker). */
static bool search_records(PyObject *list, const record_maker *m, const r1_i64 *ns, Py_ssize_t count,
                           Py_ssize_t first, Py_ssize_t last, const r1_i64 *out)
{
    const r1_i64 *g = out, *hi = out + 2 * count, *basis = out + 4 * count;
    const uint64_t *lo = (const uint64_t *)(out + 3 * count);
    const double *seconds = (const double *)(out + 8 * count);
    /* the records hold no reference cycles: collections while they are made
     * would only traverse them (a tenth of the time) */
    int collecting = PyGC_Disable();
    bool ok = true;
    for (Py_ssize_t i = first; ok && i < last; i++) {
        PyObject *record = search_record(m, ns[i], g + 2 * i, hi[i], lo[i], basis + 4 * i, seconds[i]);
        ok = record && PyList_SetItem(list, i, record) == 0;
    }
    if (collecting)
        PyGC_Enable();
    return ok;
}

/* search_many(n, count, method, k, x, y, threads, control, out).  n: an
 * int64 buffer or a range of count items.  out is
 * either (cls, names, aspect, method, k): the list of results, one cls
 * instance per n (see search_record); or a writable int64 buffer of
 * 9·count items, filled column by column (g: 2·count, sq_hi, sq_lo,
 * basis: 4·count, seconds as doubles), and None is returned. */
static PyObject *py_search_many(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"n", "count", "method", "k", "x", "y", "threads", "control", "out", NULL};
    PyObject *n_obj, *control_obj, *out_obj, *cls = NULL, *names = NULL, *shared[3];
    Py_ssize_t count;
    long long k, x, y, threads;
    const char *method_name;
    int method;
    r1_norm w;
    control_hold hold;
    r1_control control;
    Py_buffer ov;
    batch_ns nv;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OnsLLLLOO", keywords, &n_obj, &count, &method_name, &k, &x, &y,
                                     &threads, &control_obj, &out_obj) ||
        !parse_method(method_name, search_names, 4, &method, "method") || !check_ring_k(method, k) ||
        !make_norm(&w, x, y))
        return NULL;
    bool records = PyTuple_Check(out_obj);
    if (records && (!PyArg_ParseTuple(out_obj, "OOOOO", &cls, &names, &shared[0], &shared[1], &shared[2]) ||
                    !PyType_Check(cls) || !PyTuple_Check(names) || PyTuple_Size(names) != 8))
        return PyErr_Format(PyExc_TypeError, "search_many: out must be (cls, 8 field names, aspect, method, k)"
                                             " or an int64 buffer");
    if (count < 0)
        return PyErr_Format(PyExc_ValueError, "count must be >= 0");
    if ((size_t)count > PY_SSIZE_T_MAX / (9 * sizeof(r1_i64)))
        return PyErr_NoMemory();
    if (!get_batch_ns(n_obj, count, &nv))
        return NULL;
    if (!records && !get_items(out_obj, &ov, 9 * count, true, "ql", "out")) {
        release_batch_ns(&nv);
        return NULL;
    }
    PyObject *result = NULL, *list = NULL;
    record_maker maker = {0};
    bool maker_ok = records && record_maker_init(&maker, cls, names, shared);
    const r1_i64 *ns = nv.items;
    /* the outputs: g (2), sq_hi, sq_lo, basis (4), seconds per item */
    r1_i64 *out = !records ? ov.buf : count ? PyMem_Malloc((size_t)count * 9 * sizeof *out) : NULL;
    if (records && ((count && !out) || !maker_ok || !(list = PyList_New(count)))) {
        if (!PyErr_Occurred())
            PyErr_NoMemory();
    } else if (check_ns(ns, count) && get_control(control_obj, &hold, &control)) {
        r1_i64 *g = out, *hi = out + 2 * count, *basis = out + 4 * count;
        uint64_t *lo = (uint64_t *)(out + 3 * count);
        double *seconds = (double *)(out + 8 * count);
        size_t failed = 0;
        r1_batch *batch;
        r1_status s;
        Py_BEGIN_ALLOW_THREADS
        s = r1_search_many_start((r1_method)method, ns, (size_t)count, k, &w, thread_count(threads), control, g, hi, lo,
                                 basis, seconds, &batch);
        Py_END_ALLOW_THREADS
        bool ok = true;
        if (s == R1_OK) {
            /* the records of each chunk while the threads search the next ones */
            Py_ssize_t built = 0;
            while (ok && built < count) {
                size_t ready;
                Py_BEGIN_ALLOW_THREADS
                ready = r1_batch_wait(batch, records ? (size_t)built + WAIT_ITEMS : (size_t)count);
                Py_END_ALLOW_THREADS
                if ((Py_ssize_t)ready <= built)
                    break;   /* stopped: finish says why */
                ok = !records || search_records(list, &maker, ns, count, built, (Py_ssize_t)ready, out);
                built = (Py_ssize_t)ready;
            }
            if (!ok)
                r1_batch_stop(batch);   /* a record failed (MemoryError...): the rest is not wanted */
            Py_BEGIN_ALLOW_THREADS
            s = r1_batch_finish(batch, &failed);
            Py_END_ALLOW_THREADS
        }
        release_control(&hold);
        if (s != R1_OK)
            batch_error(self, s, failed, "search_many");
        else if (ok)
            result = records ? Py_NewRef(list) : Py_NewRef(Py_None);
    }
    Py_XDECREF(list);
    record_maker_clear(&maker);
    if (records)
        PyMem_Free(out);
    else
        PyBuffer_Release(&ov);
    release_batch_ns(&nv);
    return result;
}

/* Tests: the batch search's table beside the plain code (r1_exact_table_check). */
static PyObject *py_exact_table_check(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"n", "count", "checks", "depth", "x", "y", NULL};
    PyObject *n_obj;
    Py_ssize_t count, checks, depth;
    long long x, y;
    r1_norm w;
    Py_buffer nv;
    r1_i64 entries, answered, checked, accepted, wrong;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OnnnLL", keywords, &n_obj, &count, &checks, &depth, &x, &y) ||
        !make_norm(&w, x, y))
        return NULL;
    if (count < 0 || checks < 0 || depth < 0)
        return PyErr_Format(PyExc_ValueError, "count, checks and depth must be >= 0");
    if (!get_items(n_obj, &nv, count, false, "ql", "n"))
        return NULL;
    r1_status s = R1_EINVAL;
    if (check_ns(nv.buf, count)) {
        Py_BEGIN_ALLOW_THREADS
        s = r1_exact_table_check(&w, nv.buf, (size_t)count, (size_t)checks, (size_t)depth, &entries,
                                 &answered, &checked, &accepted, &wrong);
        Py_END_ALLOW_THREADS
    }
    PyBuffer_Release(&nv);
    if (s != R1_OK)
        return PyErr_Occurred() ? NULL : raise_status(self, s, "exact_table_check", NULL);
    return Py_BuildValue("(LLLLL)", (long long)entries, (long long)answered, (long long)checked,
                         (long long)accepted, (long long)wrong);
}

/* Norm bounds lo, hi of one shell, 0 <= lo <= hi < 2^64. */
static bool parse_shell(PyObject *lo_obj, PyObject *hi_obj, r1_i128 *lo, r1_i128 *hi)
{
    unsigned long long a = PyLong_AsUnsignedLongLong(lo_obj), b = PyLong_AsUnsignedLongLong(hi_obj);
    if (PyErr_Occurred()) {
        PyErr_Clear();
        PyErr_SetString(PyExc_ValueError, "lo and hi must be integers in 0..2^64-1");
        return false;
    }
    *lo = (r1_i128)a;
    *hi = (r1_i128)b;
    return true;
}

/* Tests: one shell of the Euclidean exact search, fast or plain. */
static PyObject *py_exact_shell(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"n", "lo", "hi", "threads", "reference", NULL};
    long long n, threads;
    int reference;
    PyObject *lo_obj, *hi_obj;
    r1_i128 lo, hi, best = 0;
    r1_key key = {0};
    bool found = false;
    r1_norm w;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "LOOLp", keywords, &n, &lo_obj, &hi_obj, &threads, &reference) ||
        !check_range(n, 1, INT64_MAX, "n") || !check_range(threads, 1, R1_MAX_THREADS, "threads") ||
        !parse_shell(lo_obj, hi_obj, &lo, &hi))
        return NULL;
    r1_norm_init(&w, 1, 1);
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_exact_shell(&w, n, lo, hi, (int)threads, reference, NULL, &found, &best, &key);
    Py_END_ALLOW_THREADS
    if (s != R1_OK)
        return raise_status(self, s, "exact_shell", NULL);
    if (!found)
        Py_RETURN_NONE;
    PyObject *sq = from_i128(best);
    PyObject *t = sq ? Py_BuildValue("(O(LL))", sq, (long long)key.v.p, (long long)key.v.q) : NULL;
    Py_XDECREF(sq);
    return t;
}

static PyObject *py_exact_shell_check(PyObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"n", "lo", "hi", "p_first", "p_count", NULL};
    long long n, p_first, p_count;
    PyObject *lo_obj, *hi_obj;
    r1_i128 lo, hi;
    r1_i64 candidates, passed, accepted, missed;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "LOOLL", keywords, &n, &lo_obj, &hi_obj, &p_first, &p_count) ||
        !check_range(n, 1, INT64_MAX, "n") || !check_range(p_first, 1, UINT32_MAX, "p_first") ||
        !check_range(p_count, 0, INT64_MAX, "p_count") || !parse_shell(lo_obj, hi_obj, &lo, &hi))
        return NULL;
    r1_status s;
    Py_BEGIN_ALLOW_THREADS
    s = r1_exact_shell_check(n, lo, hi, (uint64_t)p_first, (uint64_t)p_count, &candidates, &passed, &accepted, &missed);
    Py_END_ALLOW_THREADS
    if (s != R1_OK)
        return raise_status(self, s, "exact_shell_check", NULL);
    return Py_BuildValue("(LLLL)", (long long)candidates, (long long)passed, (long long)accepted, (long long)missed);
}

static PyMethodDef methods[] = {
    {"hexagonal_bound_sq", (PyCFunction)(void (*)(void))py_hexagonal_bound_sq, METH_VARARGS | METH_KEYWORDS,
     "hexagonal_bound_sq(n, x, y) -> floor(2nxy/sqrt(3)), exactly"},
    {"min_dist", (PyCFunction)(void (*)(void))py_min_dist, METH_VARARGS | METH_KEYWORDS,
     "min_dist(n, g1, g2, x, y) -> (lambda1_sq, reduced basis (p1, q1, p2, q2))"},
    {"reduce", (PyCFunction)(void (*)(void))py_reduce, METH_VARARGS | METH_KEYWORDS,
     "reduce(p1, q1, p2, q2, x, y) -> (lambda1_sq, Lagrange-Gauss reduced basis) of any integer basis"},
    {"search", (PyCFunction)(void (*)(void))py_search, METH_VARARGS | METH_KEYWORDS,
     "search(n, method, k, x, y, control[, threads[, reference]]) -> (g1, g2, lambda1_sq, basis)"},
    {"_exact_shell", (PyCFunction)(void (*)(void))py_exact_shell, METH_VARARGS | METH_KEYWORDS,
     "_exact_shell(n, lo, hi, threads, reference) -> (lambda1_sq, key generator) or None (tests)"},
    {"_exact_shell_check", (PyCFunction)(void (*)(void))py_exact_shell_check, METH_VARARGS | METH_KEYWORDS,
     "_exact_shell_check(n, lo, hi, p_first, p_count) -> (candidates, passed, accepted, missed) of the fast test (tests)"},
    {"min_dist_many", (PyCFunction)(void (*)(void))py_min_dist_many, METH_VARARGS | METH_KEYWORDS,
     "min_dist_many(n, n_count, g, count, x, y, threads, sq_hi, sq_lo, basis, control): fills the outputs"},
    {"_exact_table_check", (PyCFunction)(void (*)(void))py_exact_table_check, METH_VARARGS | METH_KEYWORDS,
     "_exact_table_check(n, count, checks, depth, x, y) -> (entries, answered, checked, accepted, wrong): tests only"},
    {"search_many", (PyCFunction)(void (*)(void))py_search_many, METH_VARARGS | METH_KEYWORDS,
     "search_many(n, count, method, k, x, y, threads, control, out) -> [cls, ...] for out = (cls, names, aspect, "
     "method, k); None for an int64 buffer out of 9*count items, filled by columns; n: int64 buffer or range"},
    {"anisotropic_search", (PyCFunction)(void (*)(void))py_anisotropic_search, METH_VARARGS | METH_KEYWORDS,
     "anisotropic_search(n, dx, dy, width, x, y, method, control) -> (g1, g2, lambda1_sq, basis, omega, w_L, similarity)"},
    {"sequence_search", (PyCFunction)(void (*)(void))py_sequence_search, METH_VARARGS | METH_KEYWORDS,
     "sequence_search(base, m_min, m_max, method, k, has_initial, g1, g2, control) -> (g1, g2, d)"},
    {"fill_points", (PyCFunction)(void (*)(void))py_fill_points, METH_VARARGS | METH_KEYWORDS, "fill_points(n, g1, g2, out[, first]): the n lattice points, or len(out) of them from first"},
    {"fill_sequence_points", (PyCFunction)(void (*)(void))py_fill_sequence_points, METH_VARARGS | METH_KEYWORDS,
     "fill_sequence_points(base, g1, g2, out[, first]): len(out) points of the lattice sequence from first"},
    {"dart_throw", (PyCFunction)(void (*)(void))py_dart_throw, METH_VARARGS | METH_KEYWORDS,
     "dart_throw(positions, visit, radius, taken, first=None, control=None): taken[i] = 1 for the darts kept "
     "(the first ones, then each visited dart unless a taken one is closer than radius)"},
    {"uv_locate", (PyCFunction)(void (*)(void))py_uv_locate, METH_VARARGS | METH_KEYWORDS,
     "uv_locate(params, cells, side_u, side_v, frame, queries, tolerance, found, bary): found[i] = the first "
     "triangle of point i's grid cell that holds it, or -1; bary[i] its barycentrics there"},
    {"spatial_order", (PyCFunction)(void (*)(void))py_spatial_order, METH_VARARGS | METH_KEYWORDS,
     "spatial_order(points, bits, order): order = the points' indices along a Z-order curve, ties by index"},
    {"area_place", (PyCFunction)(void (*)(void))py_area_place, METH_VARARGS | METH_KEYWORDS,
     "area_place(cumulative, area, order, last, corners, points, triangle, bary, xyz=None): each point's "
     "triangle, barycentrics and (unless xyz is None) position, placed by area"},
    {"tile_place", (PyCFunction)(void (*)(void))py_tile_place, METH_VARARGS | METH_KEYWORDS,
     "tile_place(corners, chart, frames, inverse, tolerance, first, counts, triangle, bary, xyz): the plane-lattice "
     "points inside each triangle projected on its chart: counted into counts, or (counts None) written"},
    {NULL, NULL, 0, NULL},
};

static int module_exec(PyObject *m)
{
    module_state *st = state_of(m);
    st->cancelled = PyErr_NewException("rank1_lattice_core.Cancelled", NULL, NULL);
    if (!st->cancelled || PyModule_AddObjectRef(m, "Cancelled", st->cancelled) < 0)
        return -1;
    /* The bounds, one source for Python, the CLI and Blender (rank1_lattice.limits). */
    PyObject *max_n = PyLong_FromLongLong(INT64_MAX);
    int failed = !max_n || PyModule_AddIntConstant(m, "MAX_ASPECT", R1_MAX_ASPECT) < 0 ||
                 PyModule_AddIntConstant(m, "MAX_K", R1_MAX_K) < 0 || PyModule_AddIntConstant(m, "MAX_M", R1_MAX_M) < 0 ||
                 PyModule_AddIntConstant(m, "FLOAT32_MAX_POINTS", R1_FLOAT32_MAX_POINTS) < 0 ||
                 PyModule_AddIntConstant(m, "MAX_THREADS", R1_MAX_THREADS) < 0 ||
                 PyModule_AddObjectRef(m, "MAX_N", max_n) < 0 || PyModule_AddObjectRef(m, "MAX_BASE", max_n) < 0;
    Py_XDECREF(max_n);
    return failed ? -1 : 0;
}

static int module_traverse(PyObject *m, visitproc visit, void *arg)
{
    module_state *st = state_of(m);
    Py_VISIT(st->cancelled);
    return 0;
}

static int module_clear(PyObject *m)
{
    module_state *st = state_of(m);
    Py_CLEAR(st->cancelled);
    return 0;
}

static void module_free(void *m)
{
    module_clear((PyObject *)m);
}

static PyModuleDef_Slot slots[] = {
    {Py_mod_exec, module_exec},
    {0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "rank1_lattice_core",
    "Exact integer core of rank1-lattice: reduction and every search (Limited API).", sizeof(module_state), methods,
    slots, module_traverse, module_clear, module_free,
};

PyMODINIT_FUNC PyInit_rank1_lattice_core(void)
{
    return PyModuleDef_Init(&module);
}
