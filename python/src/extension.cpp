// The extension module: `import blot` from Debian's python3 with build/python on PYTHONPATH.
#include "module.h"

PYBIND11_MODULE(blot, m) { blot::python::defineModule(m); }
