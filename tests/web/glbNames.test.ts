import { describe, expect, it } from 'vitest';
import { normaliseBoneName } from '../../web/lib/avatar/GlbAvatar';

describe('GLB bone names', () => {
  it('reduce common rigs to one spelling per side', () => {
    expect(normaliseBoneName('mixamorig:LeftUpLeg')).toBe('leftupleg');
    expect(normaliseBoneName('mixamorig9:RightHand')).toBe('righthand');
    expect(normaliseBoneName('J_Bip_L_UpperLeg')).toBe('leftupperleg');
    expect(normaliseBoneName('J_Bip_R_LowerArm')).toBe('rightlowerarm');
    expect(normaliseBoneName('J_Bip_C_Hips')).toBe('hips');
    expect(normaliseBoneName('thigh_l')).toBe('thighl');
    expect(normaliseBoneName('upperarm_r')).toBe('upperarmr');
  });
});
