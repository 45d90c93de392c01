# Per-target warnings and optimisation; nothing is set globally for the whole tree.
function(thermomap_target_defaults target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra>
    $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<CONFIG:Release>>:-O2>)
  target_compile_features(${target} PUBLIC cxx_std_17)
endfunction()

# thermomap_add_module(NAME SOURCES ... DEPS ... [PRIVATE_DEPS ...])
# A core module: static library tm_<name>, public headers in core/<name>/include.
function(thermomap_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(tm_${name} STATIC ${M_SOURCES})
  add_library(thermomap::${name} ALIAS tm_${name})
  target_include_directories(tm_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(tm_${name} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  thermomap_target_defaults(tm_${name})
endfunction()

# thermomap_add_test(NAME SOURCES ... DEPS ... [LABELS ...])
# A GoogleTest program registered with CTest (one CTest test per program; gtest filters stay available).
function(thermomap_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}"
    THERMOMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    THERMOMAP_BINARY_DIR="${CMAKE_BINARY_DIR}")
  thermomap_target_defaults(${name})
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
endfunction()
