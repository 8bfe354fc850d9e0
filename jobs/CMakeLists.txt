vantage_module(jobs PUBLIC_DEPS vantage::engine vantage::storage vantage::registration
  vantage::mapping vantage::planning vantage::localization vantage::hw
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
