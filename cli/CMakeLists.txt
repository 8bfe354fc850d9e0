file(GLOB cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(vantage ${cli_sources})
target_link_libraries(vantage PRIVATE vantage::jobs CLI11::CLI11 nlohmann_json::nlohmann_json
  vantage_warnings)
target_compile_definitions(vantage PRIVATE VANTAGE_VERSION="${PROJECT_VERSION}")
install(TARGETS vantage RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
