/* The few functions of Python's stable ABI that the runtime calls, declared here rather than taken
 * from Python.h: every one is looked up at run time in the Python found (never linked), so the
 * runtime builds with no Python headers or import library, for any target, and runs with any
 * CPython 3.10 or newer. Each is part of the limited API since 3.2 or earlier, with the signature
 * below (Doc/data/stable_abi.dat); Py_SetPythonHome and Py_SetProgramName are deprecated since
 * 3.11 but still in the stable ABI, and CPython 3.10 to 3.13 have them (measured). */
#ifndef QUADFMU_PYAPI_H
#define QUADFMU_PYAPI_H

#include <stddef.h>
#include <wchar.h>

typedef struct _object PyObject;    /* opaque: only passed back to Python */
typedef struct _ts PyThreadState;   /* opaque */
typedef ptrdiff_t Py_ssize_t;       /* ssize_t on POSIX, __int64 on Win64: both pointer-sized */
typedef int PyGILState_STATE;       /* an enum in Python.h */
#define Py_file_input 257

/* name, return type, parameters */
#define PYAPI_FUNCTIONS(X)                                                          \
    X(Py_GetVersion, const char *, (void))                                          \
    X(Py_IsInitialized, int, (void))                                                \
    X(PyGILState_Ensure, PyGILState_STATE, (void))                                  \
    X(PyGILState_Release, void, (PyGILState_STATE))                                 \
    X(Py_CompileString, PyObject *, (const char *, const char *, int))              \
    X(PyEval_EvalCode, PyObject *, (PyObject *, PyObject *, PyObject *))            \
    X(PyDict_New, PyObject *, (void))                                               \
    X(PyDict_GetItemString, PyObject *, (PyObject *, const char *))                 \
    X(PyObject_Str, PyObject *, (PyObject *))                                       \
    X(PyUnicode_AsUTF8AndSize, const char *, (PyObject *, Py_ssize_t *))            \
    X(Py_DecRef, void, (PyObject *))                                                \
    X(PyErr_Print, void, (void))

/* the functions that starting an interpreter needs besides */
#define PYAPI_START_FUNCTIONS(X)                                                    \
    X(Py_InitializeEx, void, (int))                                                 \
    X(Py_SetPythonHome, void, (const wchar_t *))                                    \
    X(Py_SetProgramName, void, (const wchar_t *))                                   \
    X(Py_DecodeLocale, wchar_t *, (const char *, size_t *))                         \
    X(PyEval_SaveThread, PyThreadState *, (void))

#endif
