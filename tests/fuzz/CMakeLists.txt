# libFuzzer targets (clang++ -fsanitize=fuzzer,address), run for a bounded time by ctest: the
# job-spec parser (jobs/), the reference-CSV parser (analysis/), and the whole request path
# below the socket (service/http/: Api::handle with its store).
# They are built with clang beside the main (gcc) build, straight from the sources they test; the
# request target compiles service/http/ so and links the layers below it from the gcc build.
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
        ${PROJECT_SOURCE_DIR}/jobs/json_text.cpp ${PROJECT_SOURCE_DIR}/jobs/paths/program_spec.cpp
        ${PROJECT_SOURCE_DIR}/jobs/paths/program_presets.cpp
        ${PROJECT_SOURCE_DIR}/engine/psd.cpp ${PROJECT_SOURCE_DIR}/engine/contact_params.cpp
        ${PROJECT_SOURCE_DIR}/engine/packing_io.cpp)
    set(fuzz_csv_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_csv.cpp
        ${PROJECT_SOURCE_DIR}/analysis/reference_csv.cpp)
    # the request path: service/http/ without the socket edge (http_server, gated_server)
    file(GLOB http_sources ${PROJECT_SOURCE_DIR}/service/http/*.cpp)
    list(FILTER http_sources EXCLUDE REGEX "(http_server|gated_server)\\.cpp$")
    set(fuzz_request_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_request.cpp ${http_sources})
    set(fuzz_request_libs $<TARGET_FILE:vsl_service> $<TARGET_FILE:vsl_analysis>
        $<TARGET_FILE:vsl_jobs> $<TARGET_FILE:vsl_db> $<TARGET_FILE:vsl_engine>
        -lnlopt_cxx -lsqlite3 -lspdlog -lfmt -lgomp -lpthread)
    set(fuzz_request_depends vsl_service vsl_analysis vsl_jobs vsl_db vsl_engine)
    foreach(target spec csv request)
        set(bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${target})
        add_custom_command(OUTPUT ${bin}
            COMMAND ${VSL_CLANGXX} ${fuzz_flags} -DSPDLOG_SHARED_LIB -DSPDLOG_COMPILED_LIB -DSPDLOG_FMT_EXTERNAL
                    ${fuzz_${target}_sources} ${fuzz_${target}_libs} -o ${bin}
            DEPENDS ${fuzz_${target}_sources} ${fuzz_${target}_depends}
                    ${PROJECT_SOURCE_DIR}/analysis/reference_csv.hpp ${PROJECT_SOURCE_DIR}/jobs/spec.hpp
                    ${PROJECT_SOURCE_DIR}/jobs/spec_reader.hpp
                    ${PROJECT_SOURCE_DIR}/jobs/paths/program_spec.hpp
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
