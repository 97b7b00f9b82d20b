# The Python module hdm (docs/python.md): pybind11 over the library, built for Debian's python3.
# build/python/hdm/ is the importable package (PYTHONPATH=build/python); `cmake --install --component
# python` puts it where Debian's python3 finds it (HDM_PYTHON_INSTALL_DIR under the prefix).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter (the one with python3-numpy), not a python3 earlier on PATH (pyenv, a venv).
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

pybind11_add_module(hdm_python MODULE NO_EXTRAS
  src/module.cpp
  src/bind_io.cpp
  src/bind_model.cpp
  src/bind_solvers.cpp
  src/bind_stages.cpp)
target_link_libraries(hdm_python PRIVATE hdm::hdm)
hdm_set_warnings(hdm_python)
set(HDM_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/python/hdm")
set_target_properties(hdm_python PROPERTIES
  OUTPUT_NAME _hdm
  LIBRARY_OUTPUT_DIRECTORY "${HDM_PYTHON_PACKAGE_DIR}"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

# The pure-Python part and the stubs, copied beside the module at build time.
set(HDM_PYTHON_FILES __init__.py __init__.pyi _hdm.pyi py.typed)
set(copied)
foreach(f IN LISTS HDM_PYTHON_FILES)
  add_custom_command(OUTPUT "${HDM_PYTHON_PACKAGE_DIR}/${f}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${CMAKE_CURRENT_SOURCE_DIR}/hdm/${f}" "${HDM_PYTHON_PACKAGE_DIR}/${f}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/hdm/${f}")
  list(APPEND copied "${HDM_PYTHON_PACKAGE_DIR}/${f}")
endforeach()
add_custom_target(hdm_python_files ALL DEPENDS ${copied})
add_dependencies(hdm_python hdm_python_files)

set(HDM_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages" CACHE STRING
  "Where `cmake --install` puts the hdm package, under the prefix (Debian's python3 reads /usr/local/lib/python3.X/dist-packages)")
install(TARGETS hdm_python LIBRARY DESTINATION "${HDM_PYTHON_INSTALL_DIR}/hdm" COMPONENT python)
install(FILES ${copied} DESTINATION "${HDM_PYTHON_INSTALL_DIR}/hdm" COMPONENT python)
set(HDM_PYTHON_EXECUTABLE "${Python_EXECUTABLE}" PARENT_SCOPE)
