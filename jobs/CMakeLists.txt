vantage_module(jobs PUBLIC_DEPS vantage::engine vantage::storage vantage::registration
  vantage::mapping vantage::planning vantage::localization vantage::hw
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
if(VANTAGE_WITH_MPI)
  target_link_libraries(vantage_jobs PRIVATE MPI::MPI_CXX)
  target_compile_definitions(vantage_jobs PRIVATE VANTAGE_WITH_MPI=1)
endif()
