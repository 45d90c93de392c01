<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>org.thermomap.ThermoMap</id>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>LicenseRef-proprietary</project_license>
  <developer_name>ThermoMap developers</developer_name>
  <name>ThermoMap</name>
  <summary>Thermal-infrared and LiDAR SLAM with 3D temperature maps</summary>
  <description>
    <p>
      ThermoMap turns a radiometric thermal camera and a spinning LiDAR into a trajectory and a 3D
      temperature-coloured map, from a recording or live, for building and tunnel inspection.
    </p>
    <ul>
      <li>Opens session folders, Velodyne .pcap captures, ROS1 bags and FLIR .seq, .csq, .fff and radiometric JPEG
        files, with a summary before running</li>
      <li>Thermal view on the raw 14/16-bit counts: palettes, quantile ranges, temperature in degrees Celsius
        under the cursor, spot and box statistics, LiDAR points projected into the image</li>
      <li>3D map view of the thermographic cloud, trajectory and keyframes while the pipeline runs</li>
      <li>Exports point clouds (PLY, PCD, LAS, CSV), meshes (PLY, OBJ, glTF) and trajectories (TUM, KITTI)</li>
    </ul>
  </description>
  <launchable type="desktop-id">thermomap.desktop</launchable>
  <provides>
    <binary>thermomap</binary>
    <binary>thermomap-cli</binary>
    <mediatype>application/x-thermomap-map</mediatype>
  </provides>
  <categories>
    <category>Science</category>
    <category>Engineering</category>
  </categories>
  <releases>
    <release version="0.1.0" date="2026-12-12"/>
  </releases>
  <content_rating type="oars-1.1"/>
</component>
