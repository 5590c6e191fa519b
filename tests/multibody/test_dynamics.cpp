#include <doctest/doctest.h>
#include "multibody/model.hpp"
