find_package(ZLIB REQUIRED)
vantage_module(localization PUBLIC_DEPS vantage::storage PRIVATE_DEPS ZLIB::ZLIB)
