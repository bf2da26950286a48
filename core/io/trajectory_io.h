#pragma once
// Trajectory files. Every reader rejects malformed lines, NaN/Inf values and non-rigid poses
// with a vklabel::Error "FILE:LINE: what was wrong".
//
//  - TUM: one pose a line, "timestamp tx ty tz qx qy qz qw" (quaternion order x y z w,
//    camera-to-world, metres, seconds); '#' starts a comment.
//  - 7-Scenes: one file per frame, frame-NNNNNN.pose.txt, a 4x4 row-major camera-to-world
//    matrix; frame i is at i / fps seconds.
//  - Redwood .log (Open3D trajectory.log): per pose a header line "id id n" then 4 lines of a
//    4x4 camera-to-world matrix; pose k is at k / fps seconds.
#include <string>
#include <vector>

#include "core/io/frame_source.h"
#include "core/types/trajectory.h"

namespace vklabel::io {

enum class TrajectoryFormat { Tum, SevenScenes, RedwoodLog };

Trajectory readTumTrajectory(const std::string& path);
void writeTumTrajectory(const std::string& path, const Trajectory& traj);

// `folder` holds frame-NNNNNN.pose.txt files.
Trajectory readSevenScenesPoses(const std::string& folder, double fps = 30.0);
void writeSevenScenesPoses(const std::string& folder, const Trajectory& traj);

Trajectory readRedwoodLog(const std::string& path, double fps = 30.0);
void writeRedwoodLog(const std::string& path, const Trajectory& traj);

// Chooses by content: a folder of *.pose.txt is 7-Scenes; a file whose first data line has 3
// integers is Redwood; otherwise TUM.
TrajectoryFormat detectTrajectoryFormat(const std::string& path);
Trajectory readTrajectory(const std::string& path, double fps = 30.0);

// A pose belongs to a log frame within this time.
constexpr double kMaxPoseTimeOffsetS = 0.02;
// The trajectory pose of each log frame: the one nearest in time within kMaxPoseTimeOffsetS, -1
// where there is none. A trajectory may cover part of the log (`fuse --start/--frames`), but each
// of its poses must belong to a frame of this log, else it was made from another log (throws,
// naming `path`, the pose and the log's time span).
std::vector<int> posesOfFrames(const Trajectory& traj, const FrameSource& log, const std::string& path);

}  // namespace vklabel::io
