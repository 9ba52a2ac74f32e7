"""The estimators of sot-dynamic / sot-core (2010): the ankle flexibility and the waist pose from the IMU and
the support foot, the ZMP reference from the CoM, a linear Kalman filter."""
