# One Catch2 executable per layer folder: tests/<layer>/*.cpp -> vsl_<layer>_tests, linked to the
# layer's library. Test cases tagged [long] get the ctest label "long" (excluded by default).
function(vsl_layer_tests layer)
    # one folder down too: tests/service/abuse/ (issue 22's probes against the real server)
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp
         ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*/*.cpp)
    if(NOT sources)
        return()
    endif()
    add_executable(vsl_${layer}_tests ${CMAKE_CURRENT_SOURCE_DIR}/catch_main.cpp ${sources})
    target_link_libraries(vsl_${layer}_tests PRIVATE ${ARGN} Catch2::Catch2)
    target_include_directories(vsl_${layer}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                         ${CMAKE_CURRENT_SOURCE_DIR}/${layer})
    catch_discover_tests(vsl_${layer}_tests TEST_SPEC "~[long]" TEST_PREFIX "${layer}:")
    catch_discover_tests(vsl_${layer}_tests TEST_SPEC "[long]" TEST_PREFIX "${layer}:"
                         PROPERTIES LABELS long)
endfunction()

vsl_layer_tests(engine vsl_engine)
# The engine's tests read the regression suite's packings.
target_compile_definitions(vsl_engine_tests PRIVATE VSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET vsl_db)
    vsl_layer_tests(db vsl_db)
endif()
if(TARGET vsl_jobs)
    vsl_layer_tests(jobs vsl_jobs)
endif()
if(TARGET vsl_analysis)
    vsl_layer_tests(analysis vsl_analysis)
endif()
if(TARGET vsl_service)
    vsl_layer_tests(service vsl_service vsl_regress)
endif()

# Tests against a real Slurm (label "slurm"): one executable with its own main, which exits 77
# when no Slurm is up, reported by ctest as skipped. CI starts one (scripts/slurm_local.sh).
if(TARGET vsl_service)
    file(GLOB slurm_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slurm/*.cpp)
    add_executable(vsl_slurm_tests ${slurm_sources})
    target_link_libraries(vsl_slurm_tests PRIVATE vsl_service Catch2::Catch2)
    target_include_directories(vsl_slurm_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/service)
    catch_discover_tests(vsl_slurm_tests TEST_PREFIX "slurm:"
                         PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()

# The .vtu files of `vsl show ID --vtk DIR` read back by VTK itself (Debian's python3-vtk9).
if(TARGET vsl)
    # Debian's python3 (the package's module is for it), not another python3 earlier on PATH.
    find_program(VSL_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
    add_test(NAME analysis:vtk_readback
             COMMAND ${VSL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/analysis/vtk_readback.py
                     --vsl $<TARGET_FILE:vsl>)
    set_tests_properties(analysis:vtk_readback PROPERTIES LABELS analysis TIMEOUT 600)
endif()

# The served OpenAPI document against the docs' and the suite's example specs (issue 22), with
# Debian's python3-jsonschema (scripts/setup.sh installs it): /usr/bin/python3, as that is
# where the Debian package is, whatever python3 comes first on the PATH.
if(TARGET vsl_service)
    add_test(NAME service:openapi_schemas
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/service/openapi/check_schemas.py
                     $<TARGET_FILE:vsl> ${PROJECT_SOURCE_DIR})
    set_tests_properties(service:openapi_schemas PROPERTIES TIMEOUT 120)
    # redocly lint (npm @redocly/cli, pinned in tests/service/openapi/, installed by
    # scripts/build_web.sh); skipped (77) where it is not installed
    add_test(NAME service:openapi_lint
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/service/openapi/check_schemas.py
                     $<TARGET_FILE:vsl> ${PROJECT_SOURCE_DIR} --lint
                     ${CMAKE_CURRENT_SOURCE_DIR}/service/openapi/node_modules/.bin/redocly)
    set_tests_properties(service:openapi_lint PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()

# The Python client (clients/python, issue 42) against a real `vsl serve` it starts itself: pytest
# with Debian's python3-pytest, -numpy and -pandas (scripts/setup.sh), hence /usr/bin/python3. No
# cache or bytecode written into the source tree.
if(TARGET vsl)
    add_test(NAME python:client
             COMMAND ${CMAKE_COMMAND} -E env VSL_BIN=$<TARGET_FILE:vsl> PYTHONDONTWRITEBYTECODE=1
                     /usr/bin/python3 -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python:client PROPERTIES LABELS python TIMEOUT 600)
endif()

# libFuzzer targets of the spec and reference-CSV parsers (label "fuzz").
add_subdirectory(fuzz)

# The web page end to end (tests/web/e2e.mjs): the service on a fresh database, Debian's chromium
# headless driven by playwright-core, a small drained test submitted through the form and checked
# in the chart; its screenshot is build/web-e2e.png. scripts/build_web.sh installs its packages.
find_program(VSL_NODE node)
if(VSL_NODE)
    add_test(NAME web:e2e
             COMMAND ${VSL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/e2e.mjs --vsl $<TARGET_FILE:vsl>
                     --web ${PROJECT_SOURCE_DIR}/web --out ${PROJECT_BINARY_DIR})
else()
    # Missing node fails the test, loudly, rather than leaving it out.
    add_test(NAME web:e2e
             COMMAND sh -c "echo 'web:e2e: node is missing: bash scripts/setup.sh installs it'; exit 1")
endif()
set_tests_properties(web:e2e PROPERTIES LABELS web TIMEOUT 600)
# The same off loopback: `vsl serve --require-token` treats its loopback bind as remote, and the
# page signs in through the URL the service prints (a session cookie), as in the Docker setup.
if(VSL_NODE)
    add_test(NAME web:e2e_remote
             COMMAND ${VSL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/e2e.mjs --vsl $<TARGET_FILE:vsl>
                     --web ${PROJECT_SOURCE_DIR}/web --out ${PROJECT_BINARY_DIR}/e2e_remote
                     --remote 1)
    set_tests_properties(web:e2e_remote PROPERTIES LABELS web TIMEOUT 600)
endif()

# The project's regression suite (regress/suite): every scene against its committed baseline.
add_test(NAME regress:suite COMMAND vsl regress ${PROJECT_SOURCE_DIR}/regress/suite)
set_tests_properties(regress:suite PROPERTIES LABELS regress TIMEOUT 600)

# catch_discover_tests splits a test name at ';' (a CMake list): the halves match no test case,
# and such a test "passed" without running. Test names use commas instead.
add_test(NAME meta:test_names_without_semicolons
         COMMAND sh -c "! grep -rnE 'TEST_CASE\\(\"[^\"]*;' '${CMAKE_CURRENT_SOURCE_DIR}' --include=*.cpp")

# The size limits of CONTRIBUTING.md (files <= 600 lines, functions <= 120), over the C++ and
# Python of every layer.
add_test(NAME meta:code_size
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/code_size.py --top 3 engine jobs db
                 analysis service regress apps bench tests scripts clients
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(meta:code_size PROPERTIES LABELS meta TIMEOUT 120)
