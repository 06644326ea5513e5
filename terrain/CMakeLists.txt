# terrafis::terrain — perception, simulator and navigation (OpenCV, PCL, Eigen); later issues.
