/**
 * bodiffusion-web as a library (`npm pack`, `npm run build:lib`): FullBody turns the three points a headset
 * tracks into a whole body and poses an avatar with it; Mannequin is an avatar that needs no file.
 */
export { FullBody } from './FullBody';
export type { Avatar, BodyPose, Calibration, FullBodyOptions, LoadProgress, Reach, TrackingReading, XrHand, XrTransform } from './FullBody';
export { Mannequin, type MannequinOptions } from './avatar/Mannequin';
export type { GlbAvatar } from './avatar/GlbAvatar';
export { CalibrationError } from './xr/calibration';
export type { Mat3, Quat, Vec3 } from './kinematics/rotations';
export type { PlantedFeet } from './live/LiveSession';
