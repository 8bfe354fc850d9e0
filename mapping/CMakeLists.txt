vantage_module(mapping PUBLIC_DEPS vantage::storage)
