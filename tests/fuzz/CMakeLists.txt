# tests/fuzz: libFuzzer targets for the Velodyne decoder + scan assembler and for the pcap reader.
#  1. Always: a bounded smoke pass built with the ordinary compiler, running each target's
#     LLVMFuzzerTestOneInput over the real recordings and deterministic mutations of them (a CTest test).
#  2. With THERMOMAP_BUILD_FUZZ and a clang++ that supports -fsanitize=fuzzer: the real libFuzzer binaries
#     (ASan + UBSan) built from the same sources by add_custom_command, and a bounded run of each (CTest).
get_filename_component(fuzz_root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(fuzz_io_sources
  ${fuzz_root}/core/io/src/velodyne.cpp
  ${fuzz_root}/core/io/src/velodyne_position.cpp
  ${fuzz_root}/core/io/src/pcap_reader.cpp
  ${fuzz_root}/core/io/src/pcap_writer.cpp)
set(fuzz_io_headers
  ${fuzz_root}/core/io/include/thermomap/io/types.h
  ${fuzz_root}/core/io/include/thermomap/io/velodyne.h
  ${fuzz_root}/core/io/include/thermomap/io/pcap_reader.h
  ${fuzz_root}/core/io/include/thermomap/io/pcap_writer.h
  ${fuzz_root}/core/io/src/velodyne_internal.h)

# 1. Smoke pass (runs: mutations per target; each finishes in a few seconds).
thermomap_add_test(test_fuzz_smoke_velodyne SOURCES fuzz_smoke_main.cpp fuzz_velodyne.cpp DEPS tm_io TIMEOUT 120)
target_compile_definitions(test_fuzz_smoke_velodyne PRIVATE THERMOMAP_FUZZ_PCAP=0 THERMOMAP_FUZZ_SMOKE_RUNS=6000)
thermomap_add_test(test_fuzz_smoke_pcap SOURCES fuzz_smoke_main.cpp fuzz_pcap.cpp DEPS tm_io TIMEOUT 120)
target_compile_definitions(test_fuzz_smoke_pcap PRIVATE THERMOMAP_FUZZ_PCAP=1 THERMOMAP_FUZZ_SMOKE_RUNS=3000)

# 2. libFuzzer with clang.
if(THERMOMAP_BUILD_FUZZ)
  find_program(THERMOMAP_CLANGXX NAMES clang++ clang++-16 clang++-15 clang++-14)
  set(fuzz_ok FALSE)
  if(THERMOMAP_CLANGXX)
    set(probe_src ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_probe.cpp)
    file(WRITE ${probe_src} "#include <cstddef>\n#include <cstdint>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
    execute_process(COMMAND ${THERMOMAP_CLANGXX} -fsanitize=fuzzer,address ${probe_src}
                            -o ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_probe
                    RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
    if(probe_rc EQUAL 0)
      set(fuzz_ok TRUE)
    endif()
  endif()
  if(fuzz_ok)
    message(STATUS "libFuzzer targets: ${THERMOMAP_CLANGXX}")
    set(pcap_include "")
    if(PCAP_INCLUDE_DIR AND NOT PCAP_INCLUDE_DIR STREQUAL "/usr/include")  # -isystem /usr/include breaks include_next
      set(pcap_include -isystem ${PCAP_INCLUDE_DIR})
    endif()
    foreach(t velodyne pcap)
      set(bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${t})
      add_custom_command(OUTPUT ${bin}
        COMMAND ${THERMOMAP_CLANGXX} -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined
                -fno-sanitize-recover=undefined
                -I${fuzz_root}/core/io/include -I${fuzz_root}/core/io/src ${pcap_include}
                ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cpp ${fuzz_io_sources} ${PCAP_LIBRARY} -o ${bin}
        DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cpp ${fuzz_io_sources} ${fuzz_io_headers}
        COMMENT "libFuzzer target fuzz_${t} (clang, ASan + UBSan)"
        VERBATIM)
      add_custom_target(fuzz_${t}_libfuzzer ALL DEPENDS ${bin})
      # Seeds copied into the build tree (libFuzzer writes new inputs into the first corpus folder).
      set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus_${t})
      set(seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds_${t})
      file(MAKE_DIRECTORY ${corpus} ${seeds})
      if(t STREQUAL "pcap")
        file(COPY ${THERMOMAP_SHARED_DATA}/velodyne/mrpt_vlp16_gps.pcap ${THERMOMAP_SHARED_DATA}/velodyne/mrpt_hdl32.pcap
                  ${THERMOMAP_SHARED_DATA}/velodyne/rustlidar_vlp16_mislabelled.pcap DESTINATION ${seeds})
        set(max_len 65536)
      else()
        file(COPY ${THERMOMAP_SHARED_DATA}/velodyne/einride_vlp16_packet.bin DESTINATION ${seeds})
        set(max_len 16384)
      endif()
      add_test(NAME test_fuzz_libfuzzer_${t}
        COMMAND ${bin} -runs=20000 -max_total_time=20 -max_len=${max_len} -rss_limit_mb=2048
                -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/crash_${t}_ ${corpus} ${seeds})
      set_tests_properties(test_fuzz_libfuzzer_${t} PROPERTIES TIMEOUT 90 LABELS fuzz
        ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")
    endforeach()
  else()
    message(STATUS "libFuzzer targets skipped: no clang++ with -fsanitize=fuzzer (smoke pass still runs)")
  endif()
endif()
