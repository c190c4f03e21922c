liquefy_module(NAME core
  SOURCES sym3.cpp error.cpp progress.cpp cancel.cpp
  DEPS Eigen3::Eigen fmt::fmt)
