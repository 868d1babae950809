# src/io: every .cpp here is in kcgmm_core, every _test.cpp a test.
kcgmm_add_concept(kcgmm_core)

# The optional modules (module_loader.hpp): where `install` puts them, and that
# folder relative to the install's bin/, so that a relocated install (and the
# build tree, bin/ → lib/kcgmm) finds them beside the program.
set(KCGMM_MODULE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/kcgmm CACHE INTERNAL "")
file(RELATIVE_PATH KCGMM_MODULE_DIR_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/kcgmm)
set_source_files_properties(module_loader.cpp TARGET_DIRECTORY kcgmm_core PROPERTIES COMPILE_DEFINITIONS
  "KCGMM_INSTALL_MODULE_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/kcgmm\";KCGMM_MODULE_DIR_FROM_BIN=\"${KCGMM_MODULE_DIR_FROM_BIN}\"")
target_link_libraries(kcgmm_core PRIVATE ${CMAKE_DL_LIBS})
