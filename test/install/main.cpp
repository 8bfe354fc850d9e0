// Reads a site map and plans its initial views through the installed libraries.
#include <iostream>

#include <vantage/planning/view_planner.hpp>
#include <vantage/storage/site_map_io.hpp>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const vantage::SiteMap map = vantage::read_site_map(argv[1]);
  std::cout << map.features.size() << " features\n";
  return map.features.empty() ? 1 : 0;
}
