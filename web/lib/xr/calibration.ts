/**
 * One-step calibration: the user stands straight and presses a button; the height of their head
 * joint (from the viewer pose through the fixed offset) against the model's standing head height
 * gives the factor that scales all tracking to the model's body. An app that knows the user's
 * height gives it instead: their eyes are at a fixed part of it (headHeightOfStature).
 */
import { HEAD, type Skeleton } from '../kinematics/skeleton';
import { VIEWER_TO_HEAD } from './xrPoses';

/** Head-joint heights outside this range are not a person standing (seated, headset on the floor…). */
export const PLAUSIBLE_HEAD_HEIGHT_M = [1.0, 2.1] as const;

/** Statures outside this range (metres) are not an adult's or a child's standing height: centimetres or feet, most likely. */
export const PLAUSIBLE_STATURE_M = [1.2, 2.3] as const;
// Eye height over stature standing (Drillis & Contini's segment table, as in Winter's Biomechanics: 0.936).
const EYES_OF_STATURE = 0.936;

export class CalibrationError extends Error {}

/** The head joint's height standing for a person `stature` metres tall: their eyes' height carried
 * through the viewer → head offset (10 cm down). */
export function headHeightOfStature(stature: number): number {
  return EYES_OF_STATURE * stature + VIEWER_TO_HEAD.pos[1];
}

/** Height of the head joint above the floor when the skeleton stands in its rest pose. */
export function standingHeadHeight(skeleton: Skeleton): number {
  const rest = skeleton.restPositions();
  return rest[HEAD][1] - Math.min(...rest.map((p) => p[1]));
}

/** The factor from the user's body to the model's, given the user's head-joint height standing. */
export function calibrationScale(userHeadHeight: number, skeleton: Skeleton): number {
  const [low, high] = PLAUSIBLE_HEAD_HEIGHT_M;
  if (!Number.isFinite(userHeadHeight) || userHeadHeight < low || userHeadHeight > high) {
    throw new CalibrationError(`head measured ${Number.isFinite(userHeadHeight) ? `${userHeadHeight.toFixed(2)} m` : 'nowhere'} above the floor; `
      + `stand up straight (a head between ${low} and ${high} m) and calibrate again`);
  }
  return standingHeadHeight(skeleton) / userHeadHeight;
}
