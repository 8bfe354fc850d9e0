vantage_module(registration PUBLIC_DEPS vantage::storage)
