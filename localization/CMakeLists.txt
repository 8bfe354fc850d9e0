vantage_module(localization PUBLIC_DEPS vantage::storage)
