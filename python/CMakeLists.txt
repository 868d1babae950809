# The `kcgmm` Python module (pybind11 + NumPy), built into ${PROJECT_BINARY_DIR}/python
# so that `PYTHONPATH=build/python /usr/bin/python3 -c "import kcgmm"` works after
# the ordinary build. Debian's interpreter is the default: the python3 first on a
# developer's PATH may be another one, without NumPy.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the kcgmm module is built for")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 2.6 CONFIG REQUIRED)

# NO_EXTRAS: no LTO (the link stays fast and free of lto-wrapper notes).
pybind11_add_module(kcgmm_python MODULE NO_EXTRAS module.cpp responsibilities.cpp)
set_target_properties(kcgmm_python PROPERTIES
  OUTPUT_NAME kcgmm
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(kcgmm_python PRIVATE kcgmm OpenMP::OpenMP_CXX)
target_compile_options(kcgmm_python PRIVATE -march=x86-64-v2)

# Stubs for editors and type checkers, next to the extension.
add_custom_command(TARGET kcgmm_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/kcgmm.pyi ${PROJECT_BINARY_DIR}/python/kcgmm.pyi
  VERBATIM)

# Debian's interpreter searches <prefix>/lib/python3.X/dist-packages for /usr/local.
# `cmake --install <build> --component python` installs the module alone.
set(KCGMM_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE STRING "Where `install` puts the kcgmm Python module (relative to CMAKE_INSTALL_PREFIX, or absolute)")
install(TARGETS kcgmm_python LIBRARY DESTINATION ${KCGMM_PYTHON_INSTALL_DIR} COMPONENT python)
# The installed module finds the optional modules (FFmpeg, OpenVDB:
# src/io/module_loader.hpp) by their path relative to its own folder, so that an
# install under any prefix works.
if(IS_ABSOLUTE "${KCGMM_PYTHON_INSTALL_DIR}")
  set(python_dir "${KCGMM_PYTHON_INSTALL_DIR}")
else()
  set(python_dir "${CMAKE_INSTALL_PREFIX}/${KCGMM_PYTHON_INSTALL_DIR}")
endif()
file(RELATIVE_PATH KCGMM_MODULE_DIR_FROM_PYTHON "${python_dir}" "${CMAKE_INSTALL_FULL_LIBDIR}/kcgmm")
set_property(SOURCE ${PROJECT_SOURCE_DIR}/src/io/module_loader.cpp TARGET_DIRECTORY kcgmm_core APPEND PROPERTY
  COMPILE_DEFINITIONS "KCGMM_MODULE_DIR_FROM_PYTHON=\"${KCGMM_MODULE_DIR_FROM_PYTHON}\"")
install(FILES kcgmm.pyi DESTINATION ${KCGMM_PYTHON_INSTALL_DIR} COMPONENT python)

if(KCGMM_BUILD_TESTS)
  add_test(NAME python_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
endif()
