# Registration: point-to-plane ICP (nanoflann k-d trees, TBB), the Ceres pose graph and
# multi-scan registration. nanoflann (header-only, /usr/include/nanoflann.hpp) and Ceres
# stay in src/: the public headers carry Eigen and storage types only.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
find_package(Ceres REQUIRED)
vantage_module(registration PUBLIC_DEPS vantage::storage PRIVATE_DEPS TBB::tbb Ceres::ceres)
target_include_directories(vantage_registration SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
