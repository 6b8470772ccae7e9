<?xml version="1.0"?>
<package format="2">
  <name>drakerelax</name>
  <version>0.0.0</version>
  <description>Robot models (URDF, primitive geometry only) for drakerelax.</description>
  <maintainer email="drakerelax@example.com">drakerelax</maintainer>
  <license>BSD-3-Clause</license>
</package>
