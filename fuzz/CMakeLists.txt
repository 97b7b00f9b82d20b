# libFuzzer targets for the C3D and TRC readers (see README.md here). Needs clang:
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DHDM_BUILD_FUZZERS=ON \
#       -DHDM_BUILD_TESTS=OFF -DHDM_BUILD_BENCHMARKS=OFF
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HDM_BUILD_FUZZERS needs clang for libFuzzer; configure with CC=clang-14 CXX=clang++-14")
endif()

# The library is instrumented for coverage and built with AddressSanitizer and
# UndefinedBehaviorSanitizer; everything that links it gets the sanitizer runtimes.
set(HDM_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_compile_options(hdm PRIVATE -fsanitize=fuzzer-no-link ${HDM_FUZZ_SANITIZERS})
target_link_options(hdm INTERFACE -fsanitize=address,undefined)

function(hdm_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE hdm::hdm)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${HDM_FUZZ_SANITIZERS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  hdm_set_warnings(${name})
endfunction()

hdm_add_fuzzer(fuzz_c3d fuzz_c3d.cpp)
hdm_add_fuzzer(fuzz_trc fuzz_trc.cpp)

# Writes a small seed corpus (every C3D processor and storage format, TRC flavours).
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE hdm::hdm)
hdm_set_warnings(fuzz_make_seeds)
