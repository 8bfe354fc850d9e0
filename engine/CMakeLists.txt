vantage_module(engine PUBLIC_DEPS TBB::tbb)
