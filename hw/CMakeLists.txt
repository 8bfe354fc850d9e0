# Embree, nlohmann_json and libpng stay private: public headers carry plain types only
# (Scene is a pimpl over the Embree BVH). Debian's libembree-dev ships embree-config.cmake
# (target `embree`); libpng is the package the mapping module already uses.
find_package(embree 3 REQUIRED)
find_package(PNG REQUIRED)
vantage_module(hw PUBLIC_DEPS vantage::storage
  PRIVATE_DEPS embree TBB::tbb nlohmann_json::nlohmann_json PNG::PNG)
