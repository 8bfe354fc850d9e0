# Fuzz targets (issue 17; fuzz/README.md): one per reader of outside bytes, each a
# source <name>.cpp that defines LLVMFuzzerTestOneInput.
#
# - With -DVANTAGE_FUZZ=ON (clang only, scripts/fuzz.sh) each becomes a libFuzzer binary
#   fuzz_<name>, with ASan and UBSan on the whole project.
# - In every build with tests, the same source is linked with replay_main.cpp into
#   replay_<name>, and ctest replays corpus/<name>/ and regressions/<name>/ through it
#   (Fuzz.<name>): CI needs no clang.
#
# The fuzz build compiles only what the readers need: the one reader source of mapping,
# planning and jobs is compiled into its target (MODULE_SOURCES) instead of linking the
# whole module, which would build OpenVDB, Ceres and PCL code under ASan for an hour on
# two cores. The replay build links the real module libraries.

set(VANTAGE_FUZZ_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# vantage_fuzz_target(NAME LIBS ... [MODULES ...] [MODULE_SOURCES ...])
#   LIBS: linked in both builds; MODULES: linked by the replay driver only, their
#   MODULE_SOURCES (with the modules' include folders) compiled into the fuzz binary.
function(vantage_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS;MODULES;MODULE_SOURCES" ${ARGN})
  if(VANTAGE_FUZZ)
    set(target fuzz_${name})
    add_executable(${target} ${name}.cpp fuzz_support.cpp)
    foreach(src IN LISTS ARG_MODULE_SOURCES)
      target_sources(${target} PRIVATE "${CMAKE_SOURCE_DIR}/${src}")
    endforeach()
    foreach(module IN LISTS ARG_MODULES)
      string(REPLACE "vantage::" "" folder "${module}")
      target_include_directories(${target} PRIVATE "${CMAKE_SOURCE_DIR}/${folder}/include")
    endforeach()
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${target} PRIVATE ${ARG_LIBS})
  else()
    set(target replay_${name})
    add_executable(${target} ${name}.cpp fuzz_support.cpp replay_main.cpp)
    target_link_libraries(${target} PRIVATE ${ARG_LIBS} ${ARG_MODULES})
    set(inputs "${VANTAGE_FUZZ_DIR}/corpus/${name}")
    # Globbed at every build, so that a regression added later is replayed without a
    # manual re-configure.
    file(GLOB regressions CONFIGURE_DEPENDS "${VANTAGE_FUZZ_DIR}/regressions/${name}/*")
    if(regressions)
      list(APPEND inputs "${VANTAGE_FUZZ_DIR}/regressions/${name}")
    endif()
    add_test(NAME Fuzz.${name} COMMAND ${target} ${inputs})
    set_tests_properties(Fuzz.${name} PROPERTIES TIMEOUT 300)
  endif()
  target_link_libraries(${target} PRIVATE vantage_warnings)
endfunction()

vantage_fuzz_target(points_ply LIBS vantage::storage)
vantage_fuzz_target(points_pcd LIBS vantage::storage)
vantage_fuzz_target(points_xyz LIBS vantage::storage)
vantage_fuzz_target(site_map_geojson LIBS vantage::storage)
vantage_fuzz_target(site_map_osm LIBS vantage::storage)
vantage_fuzz_target(tsplib LIBS vantage::storage TBB::tbb MODULES vantage::planning
  MODULE_SOURCES planning/src/tsp_tsplib.cpp planning/src/tsp_solver.cpp
    planning/src/tsp_local_search.cpp planning/src/tsp_exact.cpp)
vantage_fuzz_target(ujiindoorloc LIBS vantage::localization)
vantage_fuzz_target(scene LIBS vantage::hw)
vantage_fuzz_target(mesh_ply LIBS vantage::storage MODULES vantage::mapping
  MODULE_SOURCES mapping/src/mesh_io.cpp)
set(checkpoint_sources jobs/src/mission_state.cpp jobs/src/mission_state_read.cpp)
vantage_fuzz_target(checkpoint LIBS vantage::hw nlohmann_json::nlohmann_json MODULES vantage::jobs
  MODULE_SOURCES ${checkpoint_sources})
vantage_fuzz_target(scan_store LIBS vantage::hw nlohmann_json::nlohmann_json MODULES vantage::jobs
  MODULE_SOURCES ${checkpoint_sources})
vantage_fuzz_target(specs LIBS vantage::hw)
