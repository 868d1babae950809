// The command line both three.js export tests share:
//   --kcgmm BIN --fixture BIN --modules NODE_MODULES --work DIR [MODEL...]
export function makeFail(name) {
  return (message) => {
    console.error(`${name}: FAIL: ${message}`);
    process.exit(1);
  };
}

export function parseArgs(fail, defaultModels) {
  const args = { models: [] };
  for (let i = 2; i < process.argv.length; ++i) {
    const a = process.argv[i];
    if (a.startsWith('--')) args[a.slice(2)] = process.argv[++i];
    else args.models.push(a);
  }
  for (const key of ['kcgmm', 'fixture', 'modules', 'work'])
    if (!args[key]) fail(`missing --${key} (usage: --kcgmm BIN --fixture BIN --modules NODE_MODULES --work DIR [MODEL...])`);
  if (args.models.length === 0) args.models = defaultModels;
  return args;
}
