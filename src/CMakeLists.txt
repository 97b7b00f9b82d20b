# The hdm library: every algorithm lives here; the CLI is a thin layer over it.
file(GLOB HDM_LIBRARY_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/hdm/*/*.cpp")
file(GLOB HDM_DATA_FILES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/data/markersets/*.toml")

hdm_embed_files("${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_data.cpp" ${HDM_DATA_FILES})
configure_file("${CMAKE_CURRENT_SOURCE_DIR}/hdm/core/version.h.in"
               "${CMAKE_CURRENT_BINARY_DIR}/generated/hdm/core/version.h" @ONLY)

# Public headers are every src/hdm/<folder>/<name>.h but those named *_internal.h, plus the generated
# version.h and the umbrella hdm/hdm.h that includes them all. They are the target's header file set,
# which puts src/ and generated/ on the include path and is installed with the library (HdmInstall).
file(GLOB HDM_PUBLIC_HEADERS CONFIGURE_DEPENDS RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}"
     "${CMAKE_CURRENT_SOURCE_DIR}/hdm/*/*.h")
list(FILTER HDM_PUBLIC_HEADERS EXCLUDE REGEX "_internal\\.h$")
set(HDM_UMBRELLA_INCLUDES ${HDM_PUBLIC_HEADERS} hdm/core/version.h)
list(SORT HDM_UMBRELLA_INCLUDES)
hdm_write_umbrella_header("${CMAKE_CURRENT_BINARY_DIR}/generated/hdm/hdm.h" ${HDM_UMBRELLA_INCLUDES})

# Static: one archive the CLI, the tests and (being position-independent) the Python module link whole,
# with no shared-library ABI, soname or symbol-visibility policy to keep yet.
add_library(hdm STATIC ${HDM_LIBRARY_SOURCES} "${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_data.cpp")
add_library(hdm::hdm ALIAS hdm)
target_sources(hdm PUBLIC FILE_SET HEADERS
               BASE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/generated"
               FILES ${HDM_PUBLIC_HEADERS} "${CMAKE_CURRENT_BINARY_DIR}/generated/hdm/core/version.h"
                     "${CMAKE_CURRENT_BINARY_DIR}/generated/hdm/hdm.h")
target_compile_features(hdm PUBLIC cxx_std_20)
# ODE is private: no public header includes it (its types live in sim/*_internal.h), so a consumer needs
# ODE's library to link the archive, not its headers or its dDOUBLE.
target_link_libraries(hdm PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt Threads::Threads
                          PRIVATE PkgConfig::ODE "${HDM_ZMQ_LIBRARY}" "${HDM_SQLITE_LIBRARY}" "${HDM_PQ_LIBRARY}" tomlplusplus::tomlplusplus
                                  EXPAT::EXPAT)
target_include_directories(hdm SYSTEM PRIVATE "${HDM_SQLITE_INCLUDE_DIR}" "${HDM_PQ_INCLUDE_DIR}")
target_compile_definitions(hdm PRIVATE dDOUBLE)
hdm_set_warnings(hdm)

add_executable(hdm_cli cli/main.cpp)
file(GLOB HDM_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
list(REMOVE_ITEM HDM_CLI_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp")
target_sources(hdm_cli PRIVATE ${HDM_CLI_SOURCES})
set_target_properties(hdm_cli PROPERTIES OUTPUT_NAME hdm RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
find_package(ZLIB REQUIRED)  # hdm view gzips its page's files once
target_link_libraries(hdm_cli PRIVATE hdm::hdm CLI11::CLI11 PkgConfig::HTTPLIB ZLIB::ZLIB)

# hdm view's front end (docs/view.md): web/src and the npm packages' files it imports (three.js, uPlot;
# installed into web/node_modules by scripts/install-deps.sh), copied into the build tree's web/ folder,
# where the hdm binary beside it finds them.
set(HDM_WEB_OUT "${PROJECT_BINARY_DIR}/web")
foreach(f index.html app.js style.css)
  configure_file("${PROJECT_SOURCE_DIR}/web/src/${f}" "${HDM_WEB_OUT}/${f}" COPYONLY)
endforeach()
set(HDM_NPM "${PROJECT_SOURCE_DIR}/web/node_modules")
set(HDM_NPM_FILES three/build/three.module.min.js three/examples/jsm/controls/OrbitControls.js uplot/dist/uPlot.esm.js uplot/dist/uPlot.min.css)
foreach(f IN LISTS HDM_NPM_FILES)
  get_filename_component(name "${f}" NAME)
  if(EXISTS "${HDM_NPM}/${f}")
    configure_file("${HDM_NPM}/${f}" "${HDM_WEB_OUT}/${name}" COPYONLY)
  else()
    message(WARNING "hdm view: ${HDM_NPM}/${f} is missing; run scripts/install-deps.sh (npm ci in web/) and configure again")
  endif()
endforeach()
hdm_set_warnings(hdm_cli)
