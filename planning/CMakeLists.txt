vantage_module(planning PUBLIC_DEPS vantage::mapping vantage::storage
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json)
