# yaml-language-server: $schema=../mapping.schema.json
# A mapping file for `quadest import csv LOG.csv --mapping mapping-ned-frd.yaml --vehicle VEHICLE.yaml --out FLIGHT.csv`
# (docs/real-flights.md § Mapped CSV): a log in PX4's conventions, NED world and FRD body frames, time in ms, gyro in
# deg/s, scalar-last quaternions, accelerometer in g, rotor speeds in rpm. tests/it/replay.rs exports a simulated flight
# this way and imports it back with this very file (a_flight_exported_in_ned_frd_and_deg_s_imports_back_to_the_original).
time: {column: time_ms, unit: ms}
frames: {body: frd, world: ned}
gyro: {columns: [gx, gy, gz], unit: deg_s}
attitude: {columns: [qx, qy, qz, qw], order: xyzw}
velocity: {columns: [vn, ve, vd], unit: m_s}
accel: {columns: [ax, ay, az], unit: g}
motors: {columns: [m1, m2, m3, m4], unit: rpm}
