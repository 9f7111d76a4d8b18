#include <iostream>

#include "hfdem/version.hpp"

int main() {
    std::cout << "hfdem " << hfdem::version_string << "\n";
    return 0;
}
