<?xml version="1.0"?>
<package format="2">
  <name>ur_like_description</name>
  <version>0.0.1</version>
  <description>Test fixture: a UR5-like arm written the way third-party ROS description packages are
    (package:// mesh URIs, a world link, ee_link and tool0), with tiny generated meshes.</description>
  <maintainer email="dev@example.com">dishload</maintainer>
  <license>BSD</license>
</package>
