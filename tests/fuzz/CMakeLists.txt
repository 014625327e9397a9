# libFuzzer targets (clang++ -fsanitize=fuzzer,address), run for a bounded time by ctest: the
# job-spec parser (jobs/) and the reference-CSV parser (analysis/).
# They are built with clang beside the main (gcc) build, straight from the sources they test.
set(VSL_FUZZ_SECONDS 20 CACHE STRING "seconds each fuzz test runs under ctest")
find_program(VSL_CLANGXX NAMES clang++ clang++-16 clang++-15 clang++-14)
set(fuzz_ok FALSE)
if(VSL_CLANGXX)
    set(probe ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe.cpp)
    file(WRITE ${probe} "#include <cstdint>\n#include <cstddef>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
    execute_process(COMMAND ${VSL_CLANGXX} -fsanitize=fuzzer,address ${probe}
                            -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe
                    RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
    if(probe_rc EQUAL 0)
        set(fuzz_ok TRUE)
    endif()
endif()
if(NOT fuzz_ok)
    message(WARNING "clang++ with libFuzzer not found: the fuzz tests are skipped "
                    "(scripts/setup.sh installs clang and libclang-rt-14-dev)")
else()
    get_target_property(eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
    set(fuzz_flags -std=c++20 -O1 -g -fsanitize=fuzzer,address -ffp-contract=off
                   -I${PROJECT_SOURCE_DIR})
    foreach(inc ${eigen_inc})
        list(APPEND fuzz_flags -isystem ${inc})
    endforeach()
    set(fuzz_spec_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_spec.cpp
        ${PROJECT_SOURCE_DIR}/jobs/spec.cpp ${PROJECT_SOURCE_DIR}/jobs/spec_reader.cpp
        ${PROJECT_SOURCE_DIR}/engine/psd.cpp ${PROJECT_SOURCE_DIR}/engine/contact_params.cpp)
    set(fuzz_csv_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_csv.cpp
        ${PROJECT_SOURCE_DIR}/analysis/reference_csv.cpp)
    foreach(target spec csv)
        set(bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${target})
        add_custom_command(OUTPUT ${bin}
            COMMAND ${VSL_CLANGXX} ${fuzz_flags} ${fuzz_${target}_sources} -o ${bin}
            DEPENDS ${fuzz_${target}_sources}
                    ${PROJECT_SOURCE_DIR}/analysis/reference_csv.hpp ${PROJECT_SOURCE_DIR}/jobs/spec.hpp
                    ${PROJECT_SOURCE_DIR}/jobs/spec_reader.hpp
            COMMENT "Building libFuzzer target fuzz_${target} with clang"
            VERBATIM)
        add_custom_target(vsl_fuzz_${target} ALL DEPENDS ${bin})
        add_test(NAME fuzz:${target}
                 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh ${bin}
                         ${CMAKE_CURRENT_BINARY_DIR}/corpus_${target}
                         ${CMAKE_CURRENT_SOURCE_DIR}/seeds_${target} ${VSL_FUZZ_SECONDS})
        set_tests_properties(fuzz:${target} PROPERTIES LABELS fuzz
                             TIMEOUT 600)
    endforeach()
endif()
