#include "surf/reward/query_sampler.h"

#include "surf/common/check.h"

namespace surf::reward {

SegmentPairs sample_queries(const EpisodeStore& episodes, RewardEnsemble& ensemble, const PairStore& labelled,
                            const QuerySamplingConfig& config, int num_queries, bool first_round, Rng& rng) {
  require(num_queries >= 0, str("sample_queries: num_queries must be >= 0, got ", num_queries));
  require(episodes.feature_dim() == ensemble.config().input_dim(),
          str("sample_queries: episode features ", episodes.feature_dim(), ", ensemble input ",
              ensemble.config().input_dim()));
  const QueryScheme scheme = first_round ? QueryScheme::kUniform : config.scheme;
  const int candidates = candidate_count(scheme, num_queries, config.large_batch);
  SegmentPairs pool = episodes.sample_pairs(candidates, config.segment_length, rng);
  if (scheme == QueryScheme::kUniform) return pool;

  SelectionInput input;
  input.scheme = scheme;
  input.num_queries = num_queries;
  MemberReturns r0, r1;
  if (scheme != QueryScheme::kKCenter) {
    ensemble.segment_returns(pool, r0, r1);
    input.returns_first = &r0;
    input.returns_second = &r1;
  }
  Matrix candidate_features, labelled_features;
  if (scheme == QueryScheme::kKCenter || scheme == QueryScheme::kKCenterDisagreement ||
      scheme == QueryScheme::kKCenterEntropy) {
    require(labelled.length() == config.segment_length,
            str("sample_queries: labelled pairs have ", labelled.length(), " steps, queries ", config.segment_length));
    const int obs_dim = ensemble.config().obs_dim;
    candidate_features = state_features(pool, obs_dim);
    labelled_features = labelled.state_features(obs_dim);
    input.candidate_features = &candidate_features;
    input.labelled_features = &labelled_features;
  }
  return pool.select(select_queries(input, candidates));
}

}  // namespace surf::reward
