vantage_module(hw PUBLIC_DEPS vantage::storage)
