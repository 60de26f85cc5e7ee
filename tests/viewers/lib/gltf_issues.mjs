// Classification of Khronos glTF validator messages for the avatar checks.

// True when a validator message concerns skins, joints/weights or animations (by JSON pointer or code).
export function isSkinOrAnimationIssue(message) {
  const pointer = message.pointer ?? "";
  if (/^\/(skins|animations)(\/|$)/.test(pointer)) return true;
  if (/\/attributes\/(JOINTS|WEIGHTS)_\d+/.test(pointer)) return true;
  return /SKIN|JOINT|WEIGHT|ANIMATION|IBM|INVERSE_BIND/.test(message.code ?? "");
}
