# One Catch2 executable per layer folder: tests/<layer>/*.cpp -> vsl_<layer>_tests, linked to the
# layer's library. Test cases tagged [long] get the ctest label "long" (excluded by default).
function(vsl_layer_tests layer)
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
    if(NOT sources)
        return()
    endif()
    add_executable(vsl_${layer}_tests ${CMAKE_CURRENT_SOURCE_DIR}/catch_main.cpp ${sources})
    target_link_libraries(vsl_${layer}_tests PRIVATE ${ARGN} Catch2::Catch2)
    target_include_directories(vsl_${layer}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    catch_discover_tests(vsl_${layer}_tests TEST_SPEC "~[long]" TEST_PREFIX "${layer}:")
    catch_discover_tests(vsl_${layer}_tests TEST_SPEC "[long]" TEST_PREFIX "${layer}:"
                         PROPERTIES LABELS long)
endfunction()

vsl_layer_tests(engine vsl_engine)
if(TARGET vsl_db)
    vsl_layer_tests(db vsl_db)
endif()
if(TARGET vsl_jobs)
    vsl_layer_tests(jobs vsl_jobs)
endif()
if(TARGET vsl_service)
    vsl_layer_tests(service vsl_service)
endif()

# The project's regression suite (regress/suite): every scene against its committed baseline.
add_test(NAME regress:suite COMMAND vsl regress ${PROJECT_SOURCE_DIR}/regress/suite)
set_tests_properties(regress:suite PROPERTIES LABELS regress TIMEOUT 600)
