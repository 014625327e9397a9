file(GLOB VSL_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vsl_engine STATIC ${VSL_ENGINE_SOURCES})
target_include_directories(vsl_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vsl_engine PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(vsl_engine PRIVATE -O3)
# Instruction scheduling before register allocation (off by default on x86), aware of register
# pressure: the contact law's pack (some 500 instructions) is longer than the out-of-order
# window, so the order in which its independent chains are issued shows. Paired, pinned A/B on
# an AVX2 host (Zen 3, bench/ab_pinned.sh, 12 rounds, with load_xyz4 in both builds): kernel
# 0.917, lower in 11 of 12 rounds; integrate 0.984. Scheduling reorders, it does not change one
# rounding: the bits are the same.
target_compile_options(vsl_engine PRIVATE -fschedule-insns -fsched-pressure)
